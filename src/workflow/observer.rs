//! How a caller watches the pipeline and stops it.

use crate::learn::EpisodeReport;
use crate::reduce::{Progress, Trial, TrialObserver};

/// A step of [`super::extract`], as [`Observer::phase`] hears it.
///
/// ```
/// use std::sync::Mutex;
/// use friq::workflow::{Observer, Phase};
///
/// #[derive(Default)]
/// struct Phases(Mutex<Vec<Phase>>);
///
/// impl Observer for Phases {
///     fn phase(&self, phase: Phase, _what: &str) {
///         self.0.lock().unwrap().push(phase);
///     }
/// }
///
/// let phases = Phases::default();
/// phases.phase(Phase::Train, "cart-pole");
/// assert_eq!(*phases.0.lock().unwrap(), [Phase::Train]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Learning the rule-base (docs/friq-spec.md 3).
    Train,
    /// Reducing it (docs/friq-spec.md 5).
    Reduce,
    /// Writing the report folder.
    Report,
}

/// Progress and cancellation of a workflow. Every method has a default that does nothing, so
/// an observer implements only what it shows; `stop_requested` is asked after every episode
/// and before every batch of reduction trials (Ctrl-C in the CLI).
///
/// ```
/// use std::sync::atomic::{AtomicUsize, Ordering};
/// use friq::workflow::{self, EpisodeReport, Observer};
///
/// /// Stops training after three episodes.
/// #[derive(Default)]
/// struct Three(AtomicUsize);
///
/// impl Observer for Three {
///     fn episode(&self, _report: &EpisodeReport) {
///         self.0.fetch_add(1, Ordering::Relaxed);
///     }
///     fn stop_requested(&self) -> bool {
///         self.0.load(Ordering::Relaxed) >= 3
///     }
/// }
///
/// let dir = tempfile::tempdir()?;
/// let seed = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let trained = workflow::train_to_file(&seed, &[], &dir.path().join("out.frb"), &Three::default())?;
/// assert!(trained.summary.interrupted);
/// assert_eq!(trained.summary.episodes, 3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub trait Observer: Sync {
    /// A phase of [`super::extract`] starts; `what` names its input or strategy.
    fn phase(&self, _phase: Phase, _what: &str) {}
    /// Training starts and will run at most `max_episodes` episodes.
    fn training_started(&self, _max_episodes: usize) {}
    /// An episode of training ended.
    fn episode(&self, _report: &EpisodeReport) {}
    /// A reduction starts.
    fn reduction_started(&self) {}
    /// A reduction trial ended; `rules_left` are the rules of the current rule-base.
    fn trial(&self, _trial: &Trial, _rules_left: usize) {}
    /// A long reduction judged another candidate (forward selection); called often.
    fn reduction_progress(&self, _progress: &Progress) {}
    /// A run of a sweep finished (`resumed`: kept from an earlier sweep into the same folder).
    fn run_finished(&self, _run: &super::RunRecord, _resumed: bool) {}
    /// A training or reduction ended (clear a progress bar here).
    fn finished(&self) {}
    /// Whether to stop after the current episode or trial; what was learned or accepted so far
    /// is still written.
    fn stop_requested(&self) -> bool {
        false
    }
}

/// Shows nothing and never stops.
///
/// ```
/// use friq::workflow::{Observer, Silent};
///
/// assert!(!Silent.stop_requested());
/// ```
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Observer for Silent {}

/// An [`Observer`] seen by the reduction frame.
pub(super) struct Trials<'a>(pub &'a dyn Observer);

impl TrialObserver for Trials<'_> {
    fn trial(&self, trial: &Trial, rules_left: usize) {
        self.0.trial(trial, rules_left);
    }

    fn progress(&self, progress: &Progress) {
        self.0.reduction_progress(progress);
    }

    fn stop_requested(&self) -> bool {
        self.0.stop_requested()
    }
}
