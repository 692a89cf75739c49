//! Labelled laser scans, grouped into recordings: the rooms of a Domestic Rooms folder (one
//! file per room), a CARMEN log with its label file, a simulated tour.
//!
//! A [`ScanSet`] keeps every scan, labelled or not, in recording order, so that it can also be
//! run as a sequence through a temporal integrator (`placekit_eval`'s `Sequence::from`: one
//! segment per group, the integrator restarts at each). Labels are kept as written; which of them are
//! classes is the caller's choice ([`ScanSet::labelled`]). The label `transition` (and `-`)
//! written by simulated tours for poses in no room reads as unlabelled.

use std::path::Path;

use crate::io::carmen::{self, CarmenOptions};
use crate::io::dr;
use crate::io::labels::TimedLabels;
use crate::io::{ReadOptions, SkippedLine};
use crate::Scan;
use placekit_core::{ClassSet, Error, Result};

/// Labels that mean "no room" in DR rows.
pub const UNLABELLED: &[&str] = &["transition", "-", "none"];

/// Labelled scans in groups.
#[derive(Clone, Debug, Default)]
pub struct ScanSet {
    /// The scans in order.
    pub scans: Vec<Scan>,
    /// Each scan's label as written, if any.
    pub labels: Vec<Option<String>>,
    /// Each scan's group index.
    pub group: Vec<usize>,
    /// Group names (room names, log paths), one per group.
    pub groups: Vec<String>,
    /// Lines lenient readers skipped, with their file.
    pub skipped: Vec<(String, SkippedLine)>,
}

fn label_of(s: &str) -> Option<String> {
    (!UNLABELLED.contains(&s)).then(|| s.to_string())
}

impl ScanSet {
    /// A CARMEN log, its scans labelled by time stamp from `labels` (unlabelled without).
    pub fn from_carmen(
        log: &Path,
        labels: Option<&Path>,
        options: CarmenOptions,
    ) -> Result<ScanSet> {
        let l = carmen::read(log, options)?;
        if l.scans.is_empty() {
            return Err(Error::dataset(
                log,
                None,
                "no laser scans (FLASER or ROBOTLASER1) in this log",
            ));
        }
        let name = log.display().to_string();
        let mut skipped: Vec<(String, SkippedLine)> =
            l.skipped.into_iter().map(|s| (name.clone(), s)).collect();
        let tags = match labels {
            Some(p) => {
                let t = TimedLabels::read(p, options.read)?;
                let tags = t.attach(&l.scans);
                if tags.iter().all(Option::is_none) {
                    return Err(Error::dataset(
                        p,
                        None,
                        format!("no label matches a scan time stamp of {name}"),
                    ));
                }
                skipped.extend(t.skipped.into_iter().map(|s| (p.display().to_string(), s)));
                tags
            }
            None => vec![None; l.scans.len()],
        };
        Ok(ScanSet {
            group: vec![0; l.scans.len()],
            labels: tags,
            scans: l.scans,
            groups: vec![name],
            skipped,
        })
    }

    /// A DR file (one room or a tour): each row labelled with its room type.
    pub fn from_dr_file(path: &Path, options: ReadOptions) -> Result<ScanSet> {
        let f = dr::read(path, options)?;
        if f.rows.is_empty() {
            return Err(Error::dataset(path, None, "no scans in this file"));
        }
        let name = path.display().to_string();
        Ok(ScanSet {
            group: vec![0; f.rows.len()],
            labels: f.rows.iter().map(|r| label_of(&r.room)).collect(),
            scans: f.rows.into_iter().map(|r| r.scan).collect(),
            groups: vec![name.clone()],
            skipped: f.skipped.into_iter().map(|s| (name.clone(), s)).collect(),
        })
    }

    /// A DR dataset folder (`DIR/<room_type>/<room>.txt`): one group per room, every scan
    /// labelled with its room's type.
    pub fn from_dr_rooms(dir: &Path, options: ReadOptions) -> Result<ScanSet> {
        let mut set = ScanSet::default();
        for room in dr::read_rooms(dir, options)? {
            let g = set.groups.len();
            set.groups.push(room.name.clone());
            set.labels.extend(std::iter::repeat_n(
                Some(room.category.clone()),
                room.scans.len(),
            ));
            set.group.extend(std::iter::repeat_n(g, room.scans.len()));
            set.scans.extend(room.scans);
            let path = room.path.display().to_string();
            set.skipped
                .extend(room.skipped.into_iter().map(|s| (path.clone(), s)));
        }
        Ok(set)
    }

    /// Reads `path`: a DR dataset folder (`DIR/<room_type>/<room>.txt`) if it is a directory
    /// with subfolders, a folder of DR files (one recording each) if it is a directory
    /// without, a CARMEN log if its name ends in `.log` or `.log.gz` (labelled from
    /// `labels`), else a DR file.
    pub fn read(path: &Path, labels: Option<&Path>, options: CarmenOptions) -> Result<ScanSet> {
        let name = path.to_string_lossy();
        if path.is_dir() {
            let entries: Vec<std::path::PathBuf> = std::fs::read_dir(path)
                .map_err(|e| Error::io(path, e))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .collect();
            if entries.iter().any(|p| p.is_dir()) {
                return ScanSet::from_dr_rooms(path, options.read);
            }
            let mut files: Vec<&std::path::PathBuf> = entries
                .iter()
                .filter(|p| {
                    let n = p.to_string_lossy();
                    n.ends_with(".txt") || n.ends_with(".txt.gz")
                })
                .collect();
            files.sort();
            if files.is_empty() {
                return Err(Error::dataset(
                    path,
                    None,
                    "no DR files (.txt, .txt.gz) and no room folders",
                ));
            }
            let mut set = ScanSet::default();
            for f in files {
                set.append(ScanSet::from_dr_file(f, options.read)?);
            }
            Ok(set)
        } else if name.ends_with(".log") || name.ends_with(".log.gz") || name.ends_with(".clf") {
            ScanSet::from_carmen(path, labels, options)
        } else {
            ScanSet::from_dr_file(path, options.read)
        }
    }

    /// Reads every source of `paths` ([`ScanSet::read`]) into one set, in order: each CARMEN
    /// log takes the next file of `labels` (there must be one per log, or none at all).
    pub fn read_all(
        paths: &[std::path::PathBuf],
        labels: &[std::path::PathBuf],
        options: CarmenOptions,
    ) -> Result<ScanSet> {
        if paths.is_empty() {
            return Err(Error::param("laser-log", "no laser data given"));
        }
        let is_log = |p: &Path| {
            let n = p.to_string_lossy();
            !p.is_dir() && (n.ends_with(".log") || n.ends_with(".log.gz") || n.ends_with(".clf"))
        };
        let logs = paths.iter().filter(|p| is_log(p)).count();
        if !labels.is_empty() && labels.len() != logs {
            return Err(Error::param(
                "labels",
                format!(
                    "{} label files for {logs} CARMEN logs: give one --labels per log, in order",
                    labels.len()
                ),
            ));
        }
        let mut next_label = labels.iter();
        let mut set = ScanSet::default();
        for p in paths {
            let l = if is_log(p) { next_label.next() } else { None };
            set.append(ScanSet::read(
                p,
                l.map(std::path::PathBuf::as_path),
                options,
            )?);
        }
        Ok(set)
    }

    /// Appends another set (its groups after this one's).
    pub fn append(&mut self, other: ScanSet) {
        let offset = self.groups.len();
        self.groups.extend(other.groups);
        self.group
            .extend(other.group.into_iter().map(|g| g + offset));
        self.labels.extend(other.labels);
        self.scans.extend(other.scans);
        self.skipped.extend(other.skipped);
    }

    /// Number of scans.
    pub fn len(&self) -> usize {
        self.scans.len()
    }

    /// True without scans.
    pub fn is_empty(&self) -> bool {
        self.scans.is_empty()
    }

    /// The distinct labels, sorted.
    pub fn label_names(&self) -> Vec<String> {
        let mut n: Vec<String> = self.labels.iter().flatten().cloned().collect();
        n.sort();
        n.dedup();
        n
    }

    /// The classes `names` (every one must label some scan), or all labels when `None`.
    pub fn classes(&self, names: Option<&[String]>) -> Result<ClassSet> {
        let all = self.label_names();
        match names {
            None => ClassSet::new(all),
            Some(names) => {
                for n in names {
                    if !all.contains(n) {
                        return Err(Error::param(
                            "classes",
                            format!(
                                "no scan is labelled `{n}`; the labels are [{}]",
                                all.join(", ")
                            ),
                        ));
                    }
                }
                ClassSet::new(names.to_vec())
            }
        }
    }

    /// The scans whose label is one of `classes`, with their class index.
    pub fn labelled(&self, classes: &ClassSet) -> (Vec<usize>, Vec<usize>) {
        let mut idx = Vec::new();
        let mut cls = Vec::new();
        for (i, l) in self.labels.iter().enumerate() {
            if let Some(c) = l.as_deref().and_then(|l| classes.index_of(l)) {
                idx.push(i);
                cls.push(c);
            }
        }
        (idx, cls)
    }

    /// The scans at `indices`, in that order, with their groups renumbered.
    pub fn select(&self, indices: &[usize]) -> ScanSet {
        let mut map = vec![usize::MAX; self.groups.len()];
        let mut groups = Vec::new();
        let mut group = Vec::with_capacity(indices.len());
        for &i in indices {
            let g = self.group[i];
            if map[g] == usize::MAX {
                map[g] = groups.len();
                groups.push(self.groups[g].clone());
            }
            group.push(map[g]);
        }
        ScanSet {
            scans: indices.iter().map(|&i| self.scans[i].clone()).collect(),
            labels: indices.iter().map(|&i| self.labels[i].clone()).collect(),
            group,
            groups,
            skipped: Vec::new(),
        }
    }

    /// The scans of each group, as indices.
    pub fn group_members(&self) -> Vec<Vec<usize>> {
        let mut m = vec![Vec::new(); self.groups.len()];
        for (i, &g) in self.group.iter().enumerate() {
            m[g].push(i);
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::dr::DrRow;
    use crate::ScanGeometry;

    fn scan(t: f64) -> Scan {
        let g = ScanGeometry {
            beams: 3,
            start_angle: 0.0,
            angle_step: 0.1,
            max_range: 5.0,
        };
        Scan::new(vec![1.0, 2.0, 3.0], g, t, None).unwrap()
    }

    #[test]
    fn dr_rooms_become_groups_and_tours_keep_transitions_unlabelled() {
        let d = tempfile::tempdir().unwrap();
        for (cat, name, n) in [("bedroom", "a", 2), ("corridor", "b", 3)] {
            std::fs::create_dir_all(d.path().join(cat)).unwrap();
            let rows: Vec<DrRow> = (0..n)
                .map(|i| DrRow {
                    scan: scan(i as f64),
                    room: cat.into(),
                })
                .collect();
            dr::write(&d.path().join(cat).join(format!("{name}.txt")), &rows).unwrap();
        }
        let set = ScanSet::read(d.path(), None, CarmenOptions::default()).unwrap();
        assert_eq!(set.len(), 5);
        assert_eq!(set.groups, ["bedroom/a", "corridor/b"]);
        assert_eq!(set.group, [0, 0, 1, 1, 1]);
        let classes = set.classes(None).unwrap();
        assert_eq!(classes.names(), ["bedroom", "corridor"]);
        assert!(set.classes(Some(&["kitchen".to_string()])).is_err());
        let sub = set.select(&[4, 2]);
        assert_eq!(sub.groups, ["corridor/b"]);

        let tour = d.path().join("tour.txt");
        let rows = vec![
            DrRow {
                scan: scan(0.0),
                room: "bedroom".into(),
            },
            DrRow {
                scan: scan(0.1),
                room: "transition".into(),
            },
        ];
        dr::write(&tour, &rows).unwrap();
        let t = ScanSet::read(&tour, None, CarmenOptions::default()).unwrap();
        assert_eq!(t.labels, [Some("bedroom".to_string()), None]);
        // A folder of DR files: one recording each.
        let tours = d.path().join("tours");
        std::fs::create_dir_all(&tours).unwrap();
        dr::write(&tours.join("a.txt"), &rows).unwrap();
        dr::write(&tours.join("b.txt.gz"), &rows).unwrap();
        let both = ScanSet::read(&tours, None, CarmenOptions::default()).unwrap();
        assert_eq!((both.len(), both.groups.len()), (4, 2));
        let (idx, cls) = t.labelled(&classes);
        assert_eq!((idx, cls), (vec![0], vec![0]));
    }
}
