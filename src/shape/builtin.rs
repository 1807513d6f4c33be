//! Built-in targets: SVG drawings from `targets/`, embedded in the binary.

/// (name, description, SVG text) of every built-in target, in listing order.
pub const BUILTIN_TARGETS: &[(&str, &str, &str)] = &[
    (
        "E",
        "letter E of the EPFL logo; doubles back along its thick middle arm",
        include_str!("../../targets/E.svg"),
    ),
    (
        "P",
        "letter P of the EPFL logo; runs round the bowl and down the stem",
        include_str!("../../targets/P.svg"),
    ),
    (
        "F",
        "letter F of the EPFL logo; doubles back along its thick middle arm",
        include_str!("../../targets/F.svg"),
    ),
    (
        "L",
        "letter L of the EPFL logo; one rounded right-angle corner",
        include_str!("../../targets/L.svg"),
    ),
    (
        "arc",
        "half circle of radius 3 pitches",
        include_str!("../../targets/arc.svg"),
    ),
    (
        "s-curve",
        "two opposite half circles of radius 1.5 pitches",
        include_str!("../../targets/s-curve.svg"),
    ),
    (
        "spiral",
        "square spiral, turns 1.5 pitches apart",
        include_str!("../../targets/spiral.svg"),
    ),
    (
        "ring",
        "closed ring of radius 2 pitches",
        include_str!("../../targets/ring.svg"),
    ),
];

/// (name, description) of the built-in targets of several shapes, designed one chain per shape
/// or more ([`super::Shapes`]).
pub const BUILTIN_SHAPES: &[(&str, &str)] = &[(
    "EPFL",
    "the letters E, P, F and L on one baseline, one stroke width apart, as the logo the paper folds (Fig. 5a): four shapes",
)];

/// The letters of the built-in `EPFL`, left to right.
pub(crate) const EPFL_LETTERS: [&str; 4] = ["E", "P", "F", "L"];

/// Names of the built-in targets of one shape, in listing order ([`BUILTIN_SHAPES`] are those of
/// several).
pub fn builtin_names() -> Vec<&'static str> {
    BUILTIN_TARGETS.iter().map(|&(name, _, _)| name).collect()
}

/// Every built-in target as (name, description): those of one shape, then those of several.
pub fn builtin_listing() -> Vec<(&'static str, &'static str)> {
    BUILTIN_TARGETS
        .iter()
        .map(|&(name, description, _)| (name, description))
        .chain(BUILTIN_SHAPES.iter().copied())
        .collect()
}

/// The names of [`builtin_listing`], comma-separated: what an unknown name is told to pick from.
pub fn builtin_listing_names() -> String {
    builtin_listing()
        .iter()
        .map(|&(name, _)| name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The SVG text of a built-in target (exact name).
pub fn builtin_svg(name: &str) -> Option<&'static str> {
    BUILTIN_TARGETS
        .iter()
        .find(|&&(n, _, _)| n == name)
        .map(|&(_, _, svg)| svg)
}
