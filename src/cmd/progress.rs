//! Progress bars on stderr for long work (hidden when stderr is not a terminal).
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use softfold::design::{ChainStep, Progress, Stage};

/// A bar of `total` units labelled `label`.
pub fn bar(total: u64, label: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template("{msg:>12} [{bar:40}] {pos}/{len} ({eta} left)")
        .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style.progress_chars("=> "));
    bar.set_message(label.to_string());
    bar
}

/// A bar following a design's [`Progress`]: the search's generations, then the simulation steps
/// of screening and verification, with the counts the library reports.
pub fn design_bar() -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(1), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template("{prefix:>12} [{bar:30}] {msg}")
        .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style.progress_chars("=> "));
    bar
}

/// Shows `progress` on a [`design_bar`].
pub fn show_design(bar: &ProgressBar, progress: &Progress) {
    let (position, length) = match progress.stage {
        Stage::Search => (progress.done, progress.total),
        Stage::Screening | Stage::Verification | Stage::Robustness => {
            (progress.steps, progress.expected_steps)
        }
    };
    bar.set_prefix(progress.stage.name());
    bar.set_length(length.max(1) as u64);
    bar.set_position(position as u64);
    bar.set_message(describe(progress));
}

/// The counts of `p` in words, as the page words them.
pub fn describe(p: &Progress) -> String {
    format!("{}{}", chain_words(p.chain.as_ref()), counts(p))
}

/// Which chain of a design of several chains `chain` is about, as a prefix; empty for one chain.
fn chain_words(chain: Option<&ChainStep>) -> String {
    chain.map_or(String::new(), |c| {
        let how = if c.designed {
            "designed"
        } else {
            "predicted by the fold table"
        };
        format!(
            "shape {} of {} ({}), chain {} of {} {how}: ",
            c.shape, c.shapes, c.piece, c.chain, c.chains
        )
    })
}

/// The stage's counts and time of `p`.
fn counts(p: &Progress) -> String {
    let force = p
        .magnet_force_n
        .map_or(String::new(), |f| format!(" at {f:?} N"));
    let counts = match p.stage {
        Stage::Search if p.forces > 1 => format!(
            "generation {} of {} ({} at each of {} magnet forces){force}",
            p.done,
            p.total,
            p.total / p.forces,
            p.forces
        ),
        Stage::Search => format!("generation {} of {}{force}", p.done, p.total),
        Stage::Screening | Stage::Verification | Stage::Robustness => format!(
            "{} of {} folds done{force}, {} of about {} steps",
            p.done, p.total, p.steps, p.expected_steps
        ),
    };
    let left = p
        .remaining_s
        .map_or(String::new(), |s| format!(", about {s:.0} s left"));
    format!("{counts}; {:.0} s{left}", p.elapsed_s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chain_of_several_is_named_before_the_counts() {
        let step = ChainStep {
            shape: 2,
            shapes: 4,
            piece: "P".into(),
            chain: 1,
            chains: 1,
            designed: true,
        };
        assert_eq!(
            chain_words(Some(&step)),
            "shape 2 of 4 (P), chain 1 of 1 designed: "
        );
        assert_eq!(chain_words(None), "");
    }
}
