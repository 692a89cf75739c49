//! Folder-per-class image sets.
//!
//! Layout: `DIR/<class>/<image>` (JPEG, PNG, PPM, PGM). With `DIR/train/<class>/...` and
//! `DIR/test/<class>/...` the set comes pre-split (15-scene, rooms6); otherwise
//! [`ImageSet::split`] makes a stratified, seeded split. For the leave-one-group-out protocol,
//! `DIR/<group>/<class>/...` (one group per home) is read by [`ImageSet::groups`].
//!
//! Listings are sorted by name, so a dataset always yields the same order. A class folder with
//! no image is an error, not a silently empty class.

use std::path::{Path, PathBuf};

use placekit_core::{ClassSet, Error, Result, SplitMix64};

/// File extensions read as images (compared case-insensitively).
pub const IMAGE_EXTENSIONS: &[&str] = &["jpg", "jpeg", "png", "ppm", "pgm", "pnm"];

/// One labelled image.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LabelledImage {
    /// The image file.
    pub path: PathBuf,
    /// Index into the set's [`ClassSet`].
    pub class: usize,
}

/// A set of labelled images.
#[derive(Clone, Debug)]
pub struct ImageSet {
    /// The classes, in order.
    pub classes: ClassSet,
    /// The images, grouped by class in class order, each class sorted by file name.
    pub items: Vec<LabelledImage>,
}

/// A train/test pair sharing one class set.
#[derive(Clone, Debug)]
pub struct SplitImageSet {
    /// Training images.
    pub train: ImageSet,
    /// Test images (same class set as `train`).
    pub test: ImageSet,
}

/// True if `path` has an image extension.
pub fn is_image_file(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| IMAGE_EXTENSIONS.iter().any(|x| x.eq_ignore_ascii_case(e)))
}

/// Sorted, non-hidden entries of `dir` that satisfy `keep`.
fn sorted_entries(dir: &Path, keep: impl Fn(&Path) -> bool) -> Result<Vec<PathBuf>> {
    let rd = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    let mut out = Vec::new();
    for entry in rd {
        let entry = entry.map_err(|e| Error::io(dir, e))?;
        let p = entry.path();
        let hidden = p
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| n.starts_with('.'));
        if !hidden && keep(&p) {
            out.push(p);
        }
    }
    out.sort();
    Ok(out)
}

/// The image files directly inside `dir`, sorted.
pub fn list_images(dir: &Path) -> Result<Vec<PathBuf>> {
    sorted_entries(dir, |p| p.is_file() && is_image_file(p))
}

fn dir_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

impl ImageSet {
    /// Reads `DIR/<class>/<image>`; classes in sorted folder order.
    pub fn from_class_folders(dir: &Path) -> Result<ImageSet> {
        let class_dirs = sorted_entries(dir, |p| p.is_dir())?;
        if class_dirs.is_empty() {
            return Err(Error::dataset(
                dir,
                None,
                "no class folders (expected DIR/<class>/<images>)",
            ));
        }
        let names: Vec<String> = class_dirs.iter().map(|p| dir_name(p)).collect();
        let classes = ClassSet::new(names).map_err(|e| Error::dataset(dir, None, e.to_string()))?;
        let mut items = Vec::new();
        for (class, d) in class_dirs.iter().enumerate() {
            let images = list_images(d)?;
            if images.is_empty() {
                return Err(Error::dataset(
                    d,
                    None,
                    "class folder holds no images (jpg, png, ppm, pgm)",
                ));
            }
            items.extend(images.into_iter().map(|path| LabelledImage { path, class }));
        }
        Ok(ImageSet { classes, items })
    }

    /// Reads `DIR/train` and `DIR/test` if both exist (the test classes must be among the
    /// training classes), or `None` if the folder is not pre-split.
    pub fn presplit(dir: &Path) -> Result<Option<SplitImageSet>> {
        let (tr, te) = (dir.join("train"), dir.join("test"));
        if !(tr.is_dir() && te.is_dir()) {
            return Ok(None);
        }
        let train = ImageSet::from_class_folders(&tr)?;
        let test = ImageSet::from_class_folders(&te)?.relabel(&train.classes, &te)?;
        Ok(Some(SplitImageSet { train, test }))
    }

    /// Every image of `dir` in one set, for protocols that draw their own splits:
    /// `DIR/train` and `DIR/test` pooled if the folder is pre-split (the two must have the
    /// same classes), else `DIR/<class>/*`.
    pub fn pooled(dir: &Path) -> Result<ImageSet> {
        match ImageSet::presplit(dir)? {
            Some(s) if s.train.classes == s.test.classes => Ok(ImageSet {
                classes: s.train.classes,
                items: s.train.items.into_iter().chain(s.test.items).collect(),
            }),
            Some(_) => Err(Error::dataset(
                dir,
                None,
                "train/ and test/ have different classes",
            )),
            None => ImageSet::from_class_folders(dir),
        }
    }

    /// Reads the training part of `dir`: `DIR/train` if present, else `DIR` itself.
    pub fn training_folder(dir: &Path) -> Result<ImageSet> {
        let tr = dir.join("train");
        if tr.is_dir() {
            ImageSet::from_class_folders(&tr)
        } else {
            ImageSet::from_class_folders(dir)
        }
    }

    /// Reads the test part of `dir`: `DIR/test` if present, else `DIR` itself.
    pub fn test_folder(dir: &Path) -> Result<ImageSet> {
        let te = dir.join("test");
        if te.is_dir() {
            ImageSet::from_class_folders(&te)
        } else {
            ImageSet::from_class_folders(dir)
        }
    }

    /// Reads `DIR/<group>/<class>/<image>`: one image set per group, all sharing the union of
    /// the groups' classes (sorted).
    pub fn groups(dir: &Path) -> Result<Vec<(String, ImageSet)>> {
        let group_dirs = sorted_entries(dir, |p| p.is_dir())?;
        if group_dirs.len() < 2 {
            return Err(Error::dataset(
                dir,
                None,
                "leave-one-group-out needs at least two group folders (DIR/<group>/<class>/<images>)",
            ));
        }
        let mut sets = Vec::new();
        let mut names: Vec<String> = Vec::new();
        for g in &group_dirs {
            let set = ImageSet::from_class_folders(g)?;
            for n in set.classes.names() {
                if !names.contains(n) {
                    names.push(n.clone());
                }
            }
            sets.push((dir_name(g), set, g.clone()));
        }
        names.sort();
        let all = ClassSet::new(names)?;
        sets.into_iter()
            .map(|(n, s, g)| Ok((n, s.relabel(&all, &g)?)))
            .collect()
    }

    /// The same images indexed into another class set that contains all of this set's classes.
    pub fn relabel(&self, classes: &ClassSet, origin: &Path) -> Result<ImageSet> {
        let map: Vec<usize> = self
            .classes
            .names()
            .iter()
            .map(|n| {
                classes.index_of(n).ok_or_else(|| {
                    Error::dataset(
                        origin,
                        None,
                        format!(
                            "class `{n}` is not among the classes [{}]",
                            classes.names().join(", ")
                        ),
                    )
                })
            })
            .collect::<Result<_>>()?;
        Ok(ImageSet {
            classes: classes.clone(),
            items: self
                .items
                .iter()
                .map(|it| LabelledImage {
                    path: it.path.clone(),
                    class: map[it.class],
                })
                .collect(),
        })
    }

    /// Keeps only the named classes, in the given order; fails on an unknown name.
    pub fn restrict(&self, names: &[String]) -> Result<ImageSet> {
        let classes = ClassSet::new(names.to_vec())?;
        for n in names {
            if self.classes.index_of(n).is_none() {
                return Err(Error::param(
                    "classes",
                    format!(
                        "`{n}` is not a class of this set; it has [{}]",
                        self.classes.names().join(", ")
                    ),
                ));
            }
        }
        let items = self
            .items
            .iter()
            .filter_map(|it| {
                classes
                    .index_of(self.classes.name(it.class))
                    .map(|class| LabelledImage {
                        path: it.path.clone(),
                        class,
                    })
            })
            .collect();
        Ok(ImageSet { classes, items })
    }

    /// Images per class, in class order.
    pub fn class_counts(&self) -> Vec<usize> {
        let mut c = vec![0; self.classes.len()];
        for it in &self.items {
            c[it.class] += 1;
        }
        c
    }

    /// A stratified split: per class, a seeded shuffle, then `train_per_class` images (or, if
    /// `None`, `1 - test_fraction` of them) for training and the rest for testing.
    pub fn split(
        &self,
        test_fraction: f64,
        train_per_class: Option<usize>,
        seed: u64,
    ) -> Result<SplitImageSet> {
        if !(0.0..1.0).contains(&test_fraction) {
            return Err(Error::param(
                "test-fraction",
                format!("{test_fraction} (must be in [0, 1))"),
            ));
        }
        let mut train = Vec::new();
        let mut test = Vec::new();
        for c in 0..self.classes.len() {
            let mut members: Vec<&LabelledImage> =
                self.items.iter().filter(|i| i.class == c).collect();
            SplitMix64::derive(seed, c as u64).shuffle(&mut members);
            let n_train = match train_per_class {
                Some(k) => k.min(members.len()),
                None => ((members.len() as f64) * (1.0 - test_fraction)).round() as usize,
            };
            if n_train == 0 || n_train == members.len() {
                return Err(Error::InvalidData(format!(
                    "class `{}` has {} images: the split leaves no training or no test image",
                    self.classes.name(c),
                    members.len()
                )));
            }
            train.extend(members[..n_train].iter().map(|&i| i.clone()));
            test.extend(members[n_train..].iter().map(|&i| i.clone()));
        }
        Ok(SplitImageSet {
            train: ImageSet {
                classes: self.classes.clone(),
                items: train,
            },
            test: ImageSet {
                classes: self.classes.clone(),
                items: test,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn touch(p: &Path) {
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, b"x").unwrap();
    }

    #[test]
    fn reads_presplit_folders_sorted_and_rejects_empty_classes() {
        let d = tempfile::tempdir().unwrap();
        for (split, class, n) in [("train", "b", 2), ("train", "a", 3), ("test", "a", 1)] {
            for i in 0..n {
                touch(&d.path().join(split).join(class).join(format!("{i}.jpg")));
            }
        }
        touch(&d.path().join("train/a/notes.txt"));
        let s = ImageSet::presplit(d.path()).unwrap().unwrap();
        assert_eq!(s.train.classes.names(), &["a", "b"]);
        assert_eq!(s.train.class_counts(), vec![3, 2]);
        assert_eq!(s.test.class_counts(), vec![1, 0]);
        std::fs::create_dir_all(d.path().join("train/c")).unwrap();
        let e = ImageSet::presplit(d.path()).unwrap_err();
        assert!(e.to_string().contains("holds no images"), "{e}");
    }

    #[test]
    fn split_is_stratified_and_seeded() {
        let d = tempfile::tempdir().unwrap();
        for class in ["x", "y"] {
            for i in 0..10 {
                touch(&d.path().join(class).join(format!("{i}.png")));
            }
        }
        let set = ImageSet::from_class_folders(d.path()).unwrap();
        let a = set.split(0.3, None, 5).unwrap();
        let b = set.split(0.3, None, 5).unwrap();
        assert_eq!(a.train.class_counts(), vec![7, 7]);
        assert_eq!(a.test.class_counts(), vec![3, 3]);
        assert_eq!(a.train.items, b.train.items);
        let c = set.split(0.0, Some(4), 5).unwrap();
        assert_eq!(c.test.class_counts(), vec![6, 6]);
        assert!(set.split(0.0, None, 5).is_err());
        let r = set.restrict(&["y".to_string()]).unwrap();
        assert_eq!(r.items.len(), 10);
        assert!(set.restrict(&["z".to_string()]).is_err());
    }

    #[test]
    fn groups_share_the_union_of_classes() {
        let d = tempfile::tempdir().unwrap();
        touch(&d.path().join("home1/kitchen/1.jpg"));
        touch(&d.path().join("home2/bedroom/1.jpg"));
        touch(&d.path().join("home2/kitchen/1.jpg"));
        let g = ImageSet::groups(d.path()).unwrap();
        assert_eq!(g.len(), 2);
        assert_eq!(g[0].1.classes.names(), &["bedroom", "kitchen"]);
        assert_eq!(g[0].1.items[0].class, 1);
    }
}
