//! Merging segments that are islands of another (placekit's own step after the seeds have
//! grown): a room whose border is mostly contact with one other room, not walls, is a piece
//! of it, as the morphological method cuts out the floor inside a ring of chairs around a
//! table. A real room touches its neighbours only across doorways, a small share of its
//! border. The largest shares are merged first, the shares measured again after each merge.

use std::collections::HashMap;

/// Merges each room of `labels` (0 = none) whose contact with one other room (4-adjacent
/// pairs of their cells) is over `share` of its border (its cells' 4-adjacent pairs with
/// anything else: walls, other rooms, the map's edge) into that room, then numbers the rooms
/// left 1, 2, ... in order.
pub fn merge_islands(labels: &mut [u32], width: usize, share: f64) {
    let rooms = labels.iter().copied().max().unwrap_or(0) as usize;
    if rooms < 2 {
        return;
    }
    // Contacts between rooms, counted once per pair of cells.
    let mut contact: HashMap<(u32, u32), usize> = HashMap::new();
    let mut border = vec![0usize; rooms + 1];
    let height = labels.len() / width;
    for y in 0..height {
        for x in 0..width {
            let a = labels[y * width + x];
            let right = if x + 1 < width {
                labels[y * width + x + 1]
            } else {
                0
            };
            let down = if y + 1 < height {
                labels[(y + 1) * width + x]
            } else {
                0
            };
            if a != 0 && (x == 0 || x + 1 == width) {
                border[a as usize] += 1;
            }
            if a != 0 && (y == 0 || y + 1 == height) {
                border[a as usize] += 1;
            }
            for b in [right, down] {
                if a == b {
                    continue;
                }
                border[a as usize] += 1;
                border[b as usize] += 1;
                if a != 0 && b != 0 {
                    *contact.entry((a.min(b), a.max(b))).or_default() += 1;
                }
            }
        }
    }
    // Union-find over rooms, merging the widest contact first while any is over a door.
    let mut parent: Vec<u32> = (0..=rooms as u32).collect();
    fn root(p: &mut [u32], mut i: u32) -> u32 {
        while p[i as usize] != i {
            p[i as usize] = p[p[i as usize] as usize];
            i = p[i as usize];
        }
        i
    }
    loop {
        // Contacts between the current groups, and each group's border.
        let mut groups: HashMap<(u32, u32), usize> = HashMap::new();
        let mut group_border = vec![0usize; rooms + 1];
        for (r, &b) in border.iter().enumerate().skip(1) {
            let g = root(&mut parent, r as u32);
            group_border[g as usize] += b;
        }
        for (&(a, b), &n) in &contact {
            let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
            if ra != rb {
                *groups.entry((ra.min(rb), ra.max(rb))).or_default() += n;
            }
        }
        // A group's border counts its contacts with the others once from each side: the
        // share is the contact over the smaller group's border.
        let best = groups
            .iter()
            .map(|(&(a, b), &n)| {
                let (island, around) = if group_border[a as usize] <= group_border[b as usize] {
                    (a, b)
                } else {
                    (b, a)
                };
                (
                    n as f64 / group_border[island as usize].max(1) as f64,
                    island,
                    around,
                )
            })
            .filter(|&(s, _, _)| s > share)
            .max_by(|x, y| x.0.total_cmp(&y.0).then((y.1, y.2).cmp(&(x.1, x.2))));
        match best {
            Some((_, island, around)) => parent[island as usize] = around,
            None => break,
        }
    }
    let mut number = vec![0u32; rooms + 1];
    let mut next = 0;
    for l in labels.iter_mut() {
        if *l == 0 {
            continue;
        }
        let r = root(&mut parent, *l) as usize;
        if number[r] == 0 {
            next += 1;
            number[r] = next;
        }
        *l = number[r];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_island_joins_the_room_around_it_and_rooms_behind_a_door_stay_apart() {
        // 12 x 8: room 1 (left) with island 2 in it; room 3 (right) through a 1-cell door.
        let rows = [
            "000000000000",
            "011111103330",
            "011221103330",
            "011221113330",
            "011111103330",
            "000000000000",
        ];
        let mut labels: Vec<u32> = rows
            .iter()
            .flat_map(|r| r.bytes().map(|b| (b - b'0') as u32))
            .collect();
        merge_islands(&mut labels, 12, 0.3);
        let at = |x: usize, y: usize| labels[y * 12 + x];
        assert_eq!(at(3, 2), at(1, 1));
        assert_ne!(at(9, 2), at(1, 1));
        assert_eq!(labels.iter().copied().max(), Some(2));
    }
}
