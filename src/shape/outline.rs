//! Outline of a region by contour tracing along pixel edges ("crack following"): one closed
//! loop per boundary, outer boundaries counter-clockwise and holes clockwise in the world frame.
use std::collections::BTreeMap;

use super::mask::{Frame, Mask};

type Corner = (i64, i64);

/// Boundary loops of the region in world coordinates, corners only (collinear pixel-edge
/// vertices dropped), in a deterministic order.
pub(crate) fn trace_outline(mask: &Mask, frame: &Frame) -> Vec<Vec<[f64; 2]>> {
    let mut outgoing = boundary_edges(mask);
    let mut loops = Vec::new();
    while let Some((&start, _)) = outgoing.iter().find(|(_, v)| !v.is_empty()) {
        let mut corners = vec![start];
        let mut at = start;
        let mut heading = (0, 0);
        loop {
            let next = take_next(&mut outgoing, at, heading);
            heading = (next.0 - at.0, next.1 - at.1);
            at = next;
            if at == start && outgoing.get(&start).is_none_or(Vec::is_empty) {
                break;
            }
            corners.push(at);
        }
        loops.push(
            drop_collinear(&corners)
                .into_iter()
                .map(|(x, y)| {
                    [
                        frame.origin[0] + x as f64 * frame.pixel_size,
                        frame.origin[1] - y as f64 * frame.pixel_size,
                    ]
                })
                .collect(),
        );
    }
    loops
}

/// Unit edges between foreground and background pixels, keyed by their start corner, directed
/// so that the foreground is on the left as seen on screen: outer boundaries run
/// counter-clockwise.
fn boundary_edges(mask: &Mask) -> BTreeMap<Corner, Vec<Corner>> {
    let mut out: BTreeMap<Corner, Vec<Corner>> = BTreeMap::new();
    for (c, r) in mask.pixels() {
        let (x, y) = (c as i64, r as i64);
        let (ci, ri) = (c as isize, r as isize);
        let sides = [
            (!mask.get_signed(ci, ri - 1), (x + 1, y), (x, y)),
            (!mask.get_signed(ci + 1, ri), (x + 1, y + 1), (x + 1, y)),
            (!mask.get_signed(ci, ri + 1), (x, y + 1), (x + 1, y + 1)),
            (!mask.get_signed(ci - 1, ri), (x, y), (x, y + 1)),
        ];
        for (open, from, to) in sides {
            if open {
                out.entry(from).or_default().push(to);
            }
        }
    }
    out
}

/// Removes and returns the edge leaving `at`; where two leave (pixels touching diagonally),
/// the right turn, which keeps diagonal neighbours in one 8-connected outline.
fn take_next(
    outgoing: &mut BTreeMap<Corner, Vec<Corner>>,
    at: Corner,
    heading: (i64, i64),
) -> Corner {
    let choices = outgoing
        .get_mut(&at)
        .expect("boundary edges form closed loops");
    let turn = |to: &Corner| {
        let d = (to.0 - at.0, to.1 - at.1);
        // Cross product in image coordinates (y down): positive is a right turn on screen.
        heading.0 * d.1 - heading.1 * d.0
    };
    let pick = (0..choices.len())
        .max_by_key(|&i| turn(&choices[i]))
        .expect("an open corner has an outgoing edge");
    choices.swap_remove(pick)
}

fn drop_collinear(corners: &[Corner]) -> Vec<Corner> {
    let n = corners.len();
    (0..n)
        .filter(|&i| {
            let (a, b, c) = (corners[(i + n - 1) % n], corners[i], corners[(i + 1) % n]);
            (b.0 - a.0) * (c.1 - b.1) - (b.1 - a.1) * (c.0 - b.0) != 0
        })
        .map(|i| corners[i])
        .collect()
}
