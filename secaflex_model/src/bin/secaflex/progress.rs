//! Progress bars on stderr for the long commands, drawn only when stderr is a terminal
//! (indicatif hides them otherwise), so scripts, pipes and `--json` output never see them.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use secaflex_model::Progress;

/// A bar named `what`, fed by the library's progress reports.
pub struct Bar(ProgressBar);

impl Bar {
    /// A bar for `what` (e.g. "starts"); hidden unless stderr is a terminal.
    pub fn new(what: &str) -> Bar {
        let bar = ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr());
        let style = ProgressStyle::with_template(&format!(
            "{{elapsed_precise}} [{{bar:30}}] {{pos}}/{{len}} {what} {{msg}}"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ");
        bar.set_style(style);
        Bar(bar)
    }

    /// Shows the report `p`.
    pub fn update(&self, p: &Progress) {
        self.0.set_length(p.total as u64);
        self.0.set_position(p.done as u64);
        self.0.set_message(p.note.clone());
    }

    /// A line above the bar (on stderr: the bar's line when it is drawn, a plain line when
    /// it is hidden).
    pub fn println(&self, line: &str) {
        if self.0.is_hidden() {
            eprintln!("{line}");
        } else {
            self.0.println(line);
        }
    }

    /// The callback the library calls.
    pub fn callback(&self) -> impl FnMut(&Progress) + '_ {
        |p| self.update(p)
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.0.finish_and_clear();
    }
}
