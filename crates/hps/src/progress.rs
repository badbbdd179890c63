//! The progress line of long commands (`report`, `optimise`): drawn on
//! stderr only when it is a terminal, cleared when the command ends. The
//! numerical crates report progress through callbacks; this module turns
//! them into an indicatif bar.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use hps_study::SizingProgress;

/// A bar of SCP solves with the current stage and the designs evaluated as
/// its message; a no-op when stderr is not a terminal.
#[derive(Clone)]
pub struct Bar {
    bar: Option<indicatif::ProgressBar>,
    /// Per sizing of the command: designs evaluated and solves finished.
    counts: Arc<Vec<[AtomicUsize; 2]>>,
    stage: Arc<std::sync::Mutex<String>>,
}

impl Bar {
    /// A bar of `solves` SCP solves over `sizings` concurrent sizings.
    pub fn new(solves: usize, sizings: usize) -> Bar {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::new(solves.max(1) as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} {elapsed:>4} {bar:30} {pos}/{len} solves  {msg}",
                )
                .expect("template"),
            );
            b.enable_steady_tick(std::time::Duration::from_millis(200));
            b
        });
        Bar {
            bar,
            counts: Arc::new(
                (0..sizings)
                    .map(|_| [AtomicUsize::new(0), AtomicUsize::new(0)])
                    .collect(),
            ),
            stage: Arc::new(std::sync::Mutex::new(String::new())),
        }
    }

    /// Names the stage the command is in.
    pub fn stage(&self, what: &str) {
        if let Ok(mut s) = self.stage.lock() {
            *s = what.to_string();
        }
        self.redraw();
    }

    /// Records the progress of sizing `k`.
    pub fn sizing(&self, k: usize, p: SizingProgress) {
        if let Some(c) = self.counts.get(k) {
            c[0].store(p.evaluations, Ordering::Relaxed);
            c[1].store(p.solves, Ordering::Relaxed);
        }
        self.redraw();
    }

    fn redraw(&self) {
        let Some(b) = &self.bar else { return };
        let sum = |i: usize| -> usize {
            self.counts
                .iter()
                .map(|c| c[i].load(Ordering::Relaxed))
                .sum()
        };
        let (evaluations, solves) = (sum(0), sum(1));
        b.set_position(solves as u64);
        let stage = self.stage.lock().map(|s| s.clone()).unwrap_or_default();
        b.set_message(if evaluations > 0 {
            format!("{stage} ({evaluations} designs evaluated)")
        } else {
            stage
        });
    }

    /// Removes the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
