//! The CLI's [`Observer`]: a progress bar on a terminal, a few milestone lines otherwise, and
//! Ctrl-C as the stop token.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

use friq::unstable::number::format as num;
use friq::workflow::EpisodeReport;
use friq::workflow::reduction::Trial;
use friq::workflow::{Observer, Phase};

/// Exit code of a run that Ctrl-C stopped: what it wrote is not a finished run.
pub const INTERRUPTED: i32 = 130;

/// How progress is shown.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// A live bar (a terminal).
    Bar,
    /// A few milestone lines (a pipe or a file).
    Milestones,
    /// Nothing.
    Quiet,
}

/// Progress on stderr and Ctrl-C.
pub struct Progress {
    mode: Mode,
    bar: Mutex<Option<ProgressBar>>,
    max_episodes: Mutex<usize>,
    stop: Arc<AtomicBool>,
    /// The latest word of a long reduction, which a ticker prints every [`TICK`] without a
    /// terminal.
    ticker: Arc<Mutex<Ticker>>,
    /// When the bar's message last changed for a reduction's progress.
    shown: Mutex<Option<Instant>>,
}

/// The latest progress line of a reduction and whether one is running.
#[derive(Default)]
struct Ticker {
    line: Option<String>,
    running: bool,
}

/// How often a reduction without a terminal says how far it got, unless
/// `FRIQ_PROGRESS_SECONDS` says otherwise ([`tick`]).
const TICK: Duration = Duration::from_secs(10);

/// [`TICK`], or `FRIQ_PROGRESS_SECONDS` (a positive number of seconds, e.g. `60` for a
/// quieter CI log) when it is set and valid.
fn tick() -> Duration {
    std::env::var("FRIQ_PROGRESS_SECONDS")
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s > 0.0 && *s < 1e9)
        .map_or(TICK, Duration::from_secs_f64)
}

/// How often a reduction's progress may change the bar's message.
const REDRAW: Duration = Duration::from_millis(100);

impl Progress {
    /// Progress for a command; `quiet` shows nothing. Installs the Ctrl-C handler.
    pub fn new(quiet: bool) -> Progress {
        let mode = if quiet {
            Mode::Quiet
        } else if std::io::stderr().is_terminal() {
            Mode::Bar
        } else {
            Mode::Milestones
        };
        Progress {
            mode,
            bar: Mutex::new(None),
            max_episodes: Mutex::new(0),
            stop: interrupt_flag(),
            ticker: Arc::new(Mutex::new(Ticker::default())),
            shown: Mutex::new(None),
        }
    }

    /// Whether Ctrl-C was pressed.
    pub fn interrupted(&self) -> bool {
        self.stop.load(Ordering::SeqCst)
    }

    fn start_bar(&self, bar: ProgressBar) {
        if self.mode == Mode::Bar {
            *self.bar.lock().unwrap_or_else(|e| e.into_inner()) = Some(bar);
        }
    }

    fn with_bar(&self, f: impl FnOnce(&ProgressBar)) {
        if let Some(bar) = self.bar.lock().unwrap_or_else(|e| e.into_inner()).as_ref() {
            f(bar);
        }
    }

    /// Start printing the latest progress line every [`tick`] until the reduction ends
    /// (without a terminal).
    fn start_ticker(&self) {
        if self.mode != Mode::Milestones {
            return;
        }
        {
            let mut t = self.ticker.lock().unwrap_or_else(|e| e.into_inner());
            *t = Ticker {
                line: None,
                running: true,
            };
        }
        let ticker = Arc::clone(&self.ticker);
        let every = tick();
        std::thread::spawn(move || {
            let step = Duration::from_millis(100).min(every);
            let mut waited = Duration::ZERO;
            loop {
                std::thread::sleep(step);
                waited += step;
                let t = ticker.lock().unwrap_or_else(|e| e.into_inner());
                if !t.running {
                    return;
                }
                if waited >= every {
                    waited = Duration::ZERO;
                    if let Some(line) = &t.line {
                        eprintln!("{line}");
                    }
                }
            }
        });
    }

    fn stop_ticker(&self) {
        self.ticker
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .running = false;
    }

    fn milestone(&self, line: &str) {
        if self.mode == Mode::Milestones {
            eprintln!("{line}");
        }
    }
}

/// Whether episode `n` of at most `max` is a milestone: the first, each quarter, the last.
fn episode_milestone(n: usize, max: usize) -> bool {
    n == 1 || n == max || (1..4).any(|q| n == max * q / 4)
}

/// Whether trial `n` is a milestone: 1, 10, 100, ...
fn trial_milestone(n: usize) -> bool {
    let mut m = 1;
    while m < n {
        m *= 10;
    }
    m == n
}

impl Observer for Progress {
    fn phase(&self, phase: Phase, what: &str) {
        let step = match phase {
            Phase::Train => "1/3 train",
            Phase::Reduce => "2/3 reduce",
            Phase::Report => "3/3 report",
        };
        if self.mode != Mode::Quiet {
            eprintln!("[{step}] {what}");
        }
    }

    fn training_started(&self, max_episodes: usize) {
        *self.max_episodes.lock().unwrap_or_else(|e| e.into_inner()) = max_episodes;
        let bar = ProgressBar::new(max_episodes as u64);
        if let Ok(style) =
            ProgressStyle::with_template("{elapsed:>4} [{bar:30}] episode {pos}/{len} {msg}")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        self.start_bar(bar);
    }

    fn episode(&self, r: &EpisodeReport) {
        let line = format!(
            "{} rules, {} steps, reward {:.6}",
            r.rules, r.outcome.steps, r.outcome.reward
        );
        self.with_bar(|bar| {
            bar.set_position(r.episode as u64);
            bar.set_message(line.clone());
        });
        let max = *self.max_episodes.lock().unwrap_or_else(|e| e.into_inner());
        if episode_milestone(r.episode, max) || r.stop || self.interrupted() {
            self.milestone(&format!("episode {}: {line}", r.episode));
        }
    }

    fn reduction_started(&self) {
        let bar = ProgressBar::new_spinner();
        if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} [{elapsed}]") {
            bar.set_style(style);
        }
        bar.enable_steady_tick(Duration::from_millis(120));
        self.start_bar(bar);
        self.start_ticker();
    }

    fn reduction_progress(&self, p: &friq::workflow::reduction::Progress) {
        if self.mode == Mode::Quiet {
            return;
        }
        {
            let mut shown = self.shown.lock().unwrap_or_else(|e| e.into_inner());
            if shown.is_some_and(|t| t.elapsed() < REDRAW) {
                return;
            }
            *shown = Some(Instant::now());
        }
        let line = p.to_string();
        self.with_bar(|bar| bar.set_message(line.clone()));
        let mut t = self.ticker.lock().unwrap_or_else(|e| e.into_inner());
        if t.running {
            t.line = Some(line);
        }
    }

    fn trial(&self, t: &Trial, left: usize) {
        let text = format!(
            "trial {}: {left} rules left, last reward {}{}",
            t.number,
            t.outcome.map_or("-".into(), |o| num(o.reward)),
            if t.accepted() { "" } else { " (rejected)" }
        );
        if trial_milestone(t.number) {
            self.milestone(&text);
        }
        self.with_bar(|bar| bar.set_message(text));
    }

    fn run_finished(&self, r: &friq::workflow::RunRecord, resumed: bool) {
        if self.mode == Mode::Quiet {
            return;
        }
        let rules = match r.rules_reduced {
            Some(n) => format!("{} -> {n} rules", r.rules_learned),
            None => format!("{} rules", r.rules_learned),
        };
        eprintln!(
            "{}{}: {} episodes, {rules}, success {}/{}, mean reward {}",
            r.name,
            if resumed { " (kept)" } else { "" },
            r.episodes,
            r.successes,
            r.judged_episodes,
            friq::unstable::number::display_number(r.mean_reward)
        );
    }

    fn finished(&self) {
        self.stop_ticker();
        if let Some(bar) = self.bar.lock().unwrap_or_else(|e| e.into_inner()).take() {
            bar.finish_and_clear();
        }
    }

    fn stop_requested(&self) -> bool {
        self.interrupted()
    }
}

/// A flag set by Ctrl-C; a second Ctrl-C exits at once.
fn interrupt_flag() -> Arc<AtomicBool> {
    static FLAG: std::sync::OnceLock<Arc<AtomicBool>> = std::sync::OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let handler_flag = flag.clone();
        // Without a handler (e.g. one is installed already) Ctrl-C keeps its default effect.
        let _ = ctrlc::set_handler(move || {
            if handler_flag.swap(true, Ordering::SeqCst) {
                std::process::exit(INTERRUPTED);
            }
        });
        flag
    })
    .clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn milestones_are_few() {
        let episodes = (1..=1000).filter(|&n| episode_milestone(n, 1000)).count();
        assert_eq!(episodes, 5);
        let trials: Vec<usize> = (1..=5000).filter(|&n| trial_milestone(n)).collect();
        assert_eq!(trials, [1, 10, 100, 1000]);
    }
}
