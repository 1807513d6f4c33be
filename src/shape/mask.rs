//! Binary raster of a target region and the frame that places its pixels in world coordinates.
use serde::{Deserialize, Serialize};

/// Offsets of the 8 neighbours, counter-clockwise starting east, in (column, row) with rows down.
/// The order matters: the thinning and connectivity tests walk the neighbourhood as a ring.
pub(crate) const RING: [(isize, isize); 8] = [
    (1, 0),
    (1, -1),
    (0, -1),
    (-1, -1),
    (-1, 0),
    (-1, 1),
    (0, 1),
    (1, 1),
];

/// A binary image, row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Mask {
    width: usize,
    height: usize,
    bits: Vec<bool>,
}

impl Mask {
    pub fn new(width: usize, height: usize) -> Mask {
        Mask {
            width,
            height,
            bits: vec![false; width * height],
        }
    }

    /// Builds a mask from a predicate on (column, row).
    pub fn from_fn(width: usize, height: usize, f: impl Fn(usize, usize) -> bool) -> Mask {
        let bits = (0..height)
            .flat_map(|r| (0..width).map(move |c| (c, r)))
            .map(|(c, r)| f(c, r))
            .collect();
        Mask {
            width,
            height,
            bits,
        }
    }

    pub fn width(&self) -> usize {
        self.width
    }

    pub fn height(&self) -> usize {
        self.height
    }

    pub fn get(&self, c: usize, r: usize) -> bool {
        self.bits[r * self.width + c]
    }

    /// Like [`Mask::get`] but outside the image is background, so neighbourhood code needs no
    /// special cases at the border.
    pub fn get_signed(&self, c: isize, r: isize) -> bool {
        c >= 0
            && r >= 0
            && (c as usize) < self.width
            && (r as usize) < self.height
            && self.get(c as usize, r as usize)
    }

    pub fn set(&mut self, c: usize, r: usize, value: bool) {
        self.bits[r * self.width + c] = value;
    }

    pub fn count(&self) -> usize {
        self.bits.iter().filter(|&&b| b).count()
    }

    /// Foreground pixels per row prefix ([`RowCounts`]).
    pub fn row_counts(&self) -> RowCounts {
        let stride = self.width + 1;
        let mut prefix = vec![0u32; stride * self.height];
        for r in 0..self.height {
            for c in 0..self.width {
                prefix[r * stride + c + 1] = prefix[r * stride + c] + u32::from(self.get(c, r));
            }
        }
        RowCounts {
            width: self.width,
            height: self.height,
            prefix,
        }
    }

    /// Foreground pixels in raster order.
    pub fn pixels(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        (0..self.height)
            .flat_map(move |r| (0..self.width).map(move |c| (c, r)))
            .filter(move |&(c, r)| self.get(c, r))
    }

    /// Foreground neighbours of (c, r) in [`RING`] order as a bit set (bit k = neighbour k).
    pub(crate) fn ring_bits(&self, c: usize, r: usize) -> u8 {
        RING.iter().enumerate().fold(0u8, |acc, (k, &(dc, dr))| {
            if self.get_signed(c as isize + dc, r as isize + dr) {
                acc | (1 << k)
            } else {
                acc
            }
        })
    }

    /// 8-connected foreground components, each a list of pixels, largest first (ties keep
    /// raster order of their first pixel, so the result is deterministic).
    pub fn components(&self) -> Vec<Vec<(usize, usize)>> {
        let mut label = vec![usize::MAX; self.bits.len()];
        let mut comps: Vec<Vec<(usize, usize)>> = Vec::new();
        for (c, r) in self.pixels() {
            if label[r * self.width + c] != usize::MAX {
                continue;
            }
            let id = comps.len();
            let mut comp = Vec::new();
            let mut stack = vec![(c, r)];
            label[r * self.width + c] = id;
            while let Some((x, y)) = stack.pop() {
                comp.push((x, y));
                for &(dc, dr) in &RING {
                    let (nx, ny) = (x as isize + dc, y as isize + dr);
                    if self.get_signed(nx, ny) {
                        let i = ny as usize * self.width + nx as usize;
                        if label[i] == usize::MAX {
                            label[i] = id;
                            stack.push((nx as usize, ny as usize));
                        }
                    }
                }
            }
            comps.push(comp);
        }
        comps.sort_by_key(|comp| std::cmp::Reverse(comp.len()));
        comps
    }

    /// Distance from the centre of foreground pixel (c, r) to the centre of the nearest
    /// background pixel (outside the image counts as background), in pixels.
    pub fn distance_to_background(&self, c: usize, r: usize) -> f64 {
        let mut best = f64::INFINITY;
        let mut ring = 1isize;
        // Any pixel in ring k is at least k away, so stop once the ring passes the best hit.
        while (ring as f64) < best {
            for dr in -ring..=ring {
                for dc in -ring..=ring {
                    if dr.abs() != ring && dc.abs() != ring {
                        continue;
                    }
                    if !self.get_signed(c as isize + dc, r as isize + dr) {
                        best = best.min(((dc * dc + dr * dr) as f64).sqrt());
                    }
                }
            }
            ring += 1;
        }
        best
    }
}

/// How many foreground pixels every row of a [`Mask`] holds up to each column: counts over any
/// run of a row in constant time.
#[derive(Clone, Debug)]
pub struct RowCounts {
    width: usize,
    height: usize,
    /// Row r's count before column c at r * (width + 1) + c.
    prefix: Vec<u32>,
}

impl RowCounts {
    /// Foreground pixels of the whole mask.
    pub fn total(&self) -> u64 {
        (0..self.height)
            .map(|r| u64::from(self.prefix[r * (self.width + 1) + self.width]))
            .sum()
    }

    /// Foreground pixels of row `r` in columns `c0..=c1` (pixels outside the mask are
    /// background).
    pub fn count(&self, r: isize, (c0, c1): (isize, isize)) -> u64 {
        if r < 0 || r as usize >= self.height {
            return 0;
        }
        let clamp = |c: isize| c.clamp(0, self.width as isize) as usize;
        let (lo, hi) = (clamp(c0), clamp(c1 + 1));
        if hi <= lo {
            return 0;
        }
        let row = r as usize * (self.width + 1);
        u64::from(self.prefix[row + hi] - self.prefix[row + lo])
    }
}

/// Places a mask in the world frame (y up): the top-left corner of pixel (0, 0) is at `origin`,
/// pixels are squares of side `pixel_size`, columns go +x and rows go -y.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    pub origin: [f64; 2],
    pub pixel_size: f64,
}

impl Frame {
    /// World coordinates of the centre of pixel (c, r); fractional pixels allowed.
    pub fn pixel_centre(&self, c: f64, r: f64) -> [f64; 2] {
        [
            self.origin[0] + (c + 0.5) * self.pixel_size,
            self.origin[1] - (r + 0.5) * self.pixel_size,
        ]
    }

    /// The pixel (column, row) containing a world point, possibly outside the image.
    pub fn pixel_of(&self, p: [f64; 2]) -> (isize, isize) {
        (
            ((p[0] - self.origin[0]) / self.pixel_size).floor() as isize,
            ((self.origin[1] - p[1]) / self.pixel_size).floor() as isize,
        )
    }
}
