//! Progress on stderr: indicatif bars (with ETA) when stderr is a terminal, plain lines otherwise,
//! so logs and tests get whole lines and no control characters.

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

/// Where progress goes: bars on a terminal, lines elsewhere.
pub struct Progress {
    multi: Option<MultiProgress>,
}

impl Progress {
    /// Bars if stderr is a terminal.
    pub fn stderr() -> Self {
        let multi = std::io::stderr()
            .is_terminal()
            .then(|| MultiProgress::with_draw_target(ProgressDrawTarget::stderr()));
        Progress { multi }
    }

    /// Whether bars are drawn (else callers print their plain progress lines with [`Progress::line`]).
    pub fn drawn(&self) -> bool {
        self.multi.is_some()
    }

    /// A bar of `len` steps starting at `pos`, labelled `prefix` (nothing without a terminal).
    pub fn bar(&self, len: u64, pos: u64, prefix: &str) -> Bar {
        let bar = self.multi.as_ref().map(|m| {
            let style = ProgressStyle::with_template(
                "[{bar:24}] {pos}/{len} {elapsed_precise} ETA {eta:>3} {wide_msg}",
            )
            .expect("a valid template")
            .progress_chars("=> ");
            // the label leads the message, which is cut to the terminal's width
            let b = ProgressBar::new(len)
                .with_style(style)
                .with_prefix(prefix.to_string())
                .with_message(prefix.to_string())
                .with_position(pos);
            b.reset_eta();
            m.add(b)
        });
        Bar { bar }
    }

    /// A whole line on stderr (above the bars, if any).
    pub fn line(&self, text: &str) {
        match &self.multi {
            Some(m) => {
                let _ = m.println(text);
            }
            None => eprintln!("{text}"),
        }
    }
}

/// One progress bar (inert without a terminal).
pub struct Bar {
    bar: Option<ProgressBar>,
}

impl Bar {
    /// One more step done, with `message` beside the bar (the last step finishes it, as
    /// [`Bar::finish`]).
    pub fn step(&self, message: String) {
        if let Some(b) = &self.bar {
            b.set_message(format!("{} {message}", b.prefix()));
            b.inc(1);
            if Some(b.position()) >= b.length() {
                b.finish_and_clear();
            }
        }
    }

    /// Done: the bar goes (what it showed is said by the lines printed around it).
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

impl Drop for Bar {
    /// A bar dropped unfinished (an error, a signal) is left where it stopped.
    fn drop(&mut self) {
        if let Some(b) = &self.bar {
            if !b.is_finished() {
                b.abandon();
            }
        }
    }
}
