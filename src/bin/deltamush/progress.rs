//! The progress bar shown while frames are evaluated (hidden when stderr is not a terminal).

use indicatif::{ProgressBar, ProgressStyle};

/// A bar counting `frames` frames.
pub fn frames_bar(frames: usize) -> ProgressBar {
    let bar = ProgressBar::new(frames as u64);
    let style = ProgressStyle::with_template(
        "{spinner} {msg} [{bar:32}] {pos}/{len} frames, {elapsed} (eta {eta})",
    )
    .expect("valid template")
    .progress_chars("=> ");
    bar.set_style(style);
    bar.set_message("baking");
    bar
}
