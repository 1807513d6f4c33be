//! Thinning a region to a one-pixel-wide, 8-connected skeleton (the centreline before pruning).
use super::mask::Mask;

const N: u8 = 1 << 2;
const E: u8 = 1 << 0;
const S: u8 = 1 << 6;
const W: u8 = 1 << 4;

/// Zhang-Suen thinning followed by removal of the redundant corner pixels it leaves, so that in
/// the result only true junctions have three or more neighbours.
pub(crate) fn skeletonize(region: &Mask) -> Mask {
    let mut skel = region.clone();
    zhang_suen(&mut skel);
    remove_redundant(&mut skel);
    skel
}

fn zhang_suen(m: &mut Mask) {
    loop {
        let first = thinning_pass(m, |b| {
            b & (N | E | S) != (N | E | S) && b & (E | S | W) != (E | S | W)
        });
        let second = thinning_pass(m, |b| {
            b & (N | E | W) != (N | E | W) && b & (N | S | W) != (N | S | W)
        });
        if !first && !second {
            break;
        }
    }
}

/// One Zhang-Suen sub-iteration: deletions are decided on the unmodified image, then applied.
fn thinning_pass(m: &mut Mask, directional: impl Fn(u8) -> bool) -> bool {
    let doomed: Vec<(usize, usize)> = m
        .pixels()
        .filter(|&(c, r)| {
            let b = m.ring_bits(c, r);
            let count = b.count_ones();
            (2..=6).contains(&count) && rises(b) == 1 && directional(b)
        })
        .collect();
    for &(c, r) in &doomed {
        m.set(c, r, false);
    }
    !doomed.is_empty()
}

/// Number of background-to-foreground transitions walking once around the ring.
fn rises(b: u8) -> u32 {
    (0..8)
        .filter(|&k| b & (1 << k) == 0 && b & (1 << ((k + 1) % 8)) != 0)
        .count() as u32
}

/// Yokoi's 8-connectivity number: 1 exactly when deleting the pixel changes neither the
/// foreground's nor the background's connectivity (a "simple" pixel).
fn connectivity_number(b: u8) -> u32 {
    let bg = |k: usize| u32::from(b & (1 << (k % 8)) == 0);
    [0, 2, 4, 6]
        .iter()
        .map(|&k| bg(k) - bg(k) * bg(k + 1) * bg(k + 2))
        .sum()
}

/// Deletes simple pixels that are not line ends, in raster order until none is left. Zhang-Suen
/// keeps some 4-connected elbows that would otherwise look like tiny junctions.
fn remove_redundant(m: &mut Mask) {
    loop {
        let mut changed = false;
        for (c, r) in m.pixels().collect::<Vec<_>>() {
            let b = m.ring_bits(c, r);
            if b.count_ones() >= 2 && connectivity_number(b) == 1 {
                m.set(c, r, false);
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
}
