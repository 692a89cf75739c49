//! A map cut into rooms: a room id per cell (0 for walls, obstacles and free cells no room
//! reached), what every segmentation method returns and the scorer reads.

use placekit_core::{Error, Result};

/// Room ids over a map's cells.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RoomMap {
    width: usize,
    height: usize,
    labels: Vec<u32>,
    rooms: usize,
}

impl RoomMap {
    /// Rooms `labels` (row-major, 0 = none, rooms 1..=`rooms`).
    pub fn new(width: usize, height: usize, labels: Vec<u32>) -> Result<RoomMap> {
        if labels.len() != width * height {
            return Err(Error::InvalidData(format!(
                "{} room labels for a map of {width} x {height} cells",
                labels.len()
            )));
        }
        let rooms = labels.iter().copied().max().unwrap_or(0) as usize;
        Ok(RoomMap {
            width,
            height,
            labels,
            rooms,
        })
    }

    /// Width in cells.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in cells.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The room id of every cell, row-major (0 = none).
    pub fn labels(&self) -> &[u32] {
        &self.labels
    }

    /// The number of rooms (the largest id).
    pub fn rooms(&self) -> usize {
        self.rooms
    }

    /// The room of cell (`x`, `y`), if any.
    pub fn room_at(&self, x: usize, y: usize) -> Option<u32> {
        if x >= self.width || y >= self.height {
            return None;
        }
        Some(self.labels[y * self.width + x]).filter(|&l| l != 0)
    }

    /// Cells per room (index 0: the cells of none).
    pub fn sizes(&self) -> Vec<usize> {
        let mut s = vec![0; self.rooms + 1];
        for &l in &self.labels {
            s[l as usize] += 1;
        }
        s
    }
}
