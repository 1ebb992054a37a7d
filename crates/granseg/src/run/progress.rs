//! Progress display: an indicatif bar with ETA and collisions per second when
//! stderr is a terminal, plain periodic lines otherwise (logs, CI).

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// What the driver reports after a step.
#[derive(Debug, Clone, Copy)]
pub struct Status {
    /// Steps done (all sessions).
    pub steps: u64,
    /// Estimated total steps of the run (transient estimate plus all blocks).
    pub total_steps: u64,
    /// Simulated time, mean free times.
    pub time_mft: f64,
    /// Gas-gas collisions done in this session.
    pub session_collisions: u64,
    /// Sampling blocks done and wanted.
    pub blocks: (usize, usize),
    /// In the transient (true) or sampling (false).
    pub transient: bool,
}

/// A progress reporter (bar or plain lines).
pub struct Reporter {
    bar: Option<ProgressBar>,
    start: Instant,
    last: Instant,
    every: Duration,
    quiet: bool,
}

impl Reporter {
    /// A reporter: a bar if stderr is a terminal and not `quiet`, else lines
    /// every `every` (none if `quiet`).
    pub fn new(quiet: bool, every: Duration) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let b = ProgressBar::new(1);
            b.set_style(
                ProgressStyle::with_template(
                    "{spinner} [{elapsed_precise}] {bar:30} {percent:>3}% ETA {eta_precise} {msg}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            b
        });
        let now = Instant::now();
        Reporter {
            bar,
            start: now,
            last: now,
            every,
            quiet,
        }
    }

    fn message(&self, s: &Status) -> String {
        let rate = s.session_collisions as f64 / self.start.elapsed().as_secs_f64().max(1e-9);
        let phase = if s.transient {
            "transient".to_string()
        } else {
            format!("block {}/{}", s.blocks.0, s.blocks.1)
        };
        format!("{phase}, t = {:.1} mft, {:.3e} coll/s", s.time_mft, rate)
    }

    /// Report (throttled to ~10 updates/s for the bar, `every` for lines).
    pub fn update(&mut self, s: &Status) {
        if self.quiet {
            return;
        }
        let now = Instant::now();
        if let Some(b) = &self.bar {
            if now.duration_since(self.last) >= Duration::from_millis(100) {
                self.last = now;
                b.set_length(s.total_steps.max(s.steps).max(1));
                b.set_position(s.steps);
                b.set_message(self.message(s));
            }
        } else if now.duration_since(self.last) >= self.every {
            self.last = now;
            let pct = 100.0 * s.steps as f64 / s.total_steps.max(s.steps).max(1) as f64;
            eprintln!(
                "[{:>7.1} s] step {} ({pct:.1}% of about {}), {}",
                self.start.elapsed().as_secs_f64(),
                s.steps,
                s.total_steps,
                self.message(s)
            );
        }
    }

    /// Print a line without breaking the bar.
    pub fn println(&self, line: &str) {
        if self.quiet {
            return;
        }
        match &self.bar {
            Some(b) => b.println(line),
            None => eprintln!("{line}"),
        }
    }

    /// Remove the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
