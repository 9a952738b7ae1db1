//! `friq.reduce(executor=)`: a reduction whose candidates' episodes a Python function runs
//! (python/friq/_judging.py spreads them over the executor's workers). The library runs the
//! reduction; [`PyJudge`] is its [`RemoteJudge`], called from the library's threads with the
//! GIL taken for the call.

use std::sync::Mutex;

use friq::workflow::{EpisodeOutcome, RemoteJudge};
use pyo3::prelude::*;

/// A Python callable `judge(text, seed, starts)` that returns the episodes of the rule file
/// `text` from the starts `0..starts` of `seed`, as `(steps, reward, success)` in start order.
pub struct PyJudge {
    judge: Py<PyAny>,
    /// The Python exception behind the first failed call, for the error's `__cause__`.
    failure: Mutex<Option<PyErr>>,
}

impl PyJudge {
    pub fn new(judge: Py<PyAny>) -> PyJudge {
        PyJudge {
            judge,
            failure: Mutex::new(None),
        }
    }

    /// The Python exception behind a failure, if any.
    pub fn take_failure(&self) -> Option<PyErr> {
        self.failure.lock().ok().and_then(|mut f| f.take())
    }

    fn call(
        &self,
        py: Python<'_>,
        rb: &friq::RuleBase,
        seed: u64,
        starts: usize,
    ) -> PyResult<Vec<EpisodeOutcome>> {
        let runs: Vec<(usize, f64, bool)> = self
            .judge
            .bind(py)
            .call1((friq::print(rb), seed, starts))?
            .extract()?;
        Ok(runs
            .into_iter()
            .map(|(steps, reward, success)| EpisodeOutcome {
                steps,
                reward,
                success,
            })
            .collect())
    }
}

impl RemoteJudge for PyJudge {
    fn episodes(
        &self,
        rb: &friq::RuleBase,
        seed: u64,
        starts: usize,
    ) -> Result<Vec<EpisodeOutcome>, friq::Error> {
        Python::attach(|py| {
            self.call(py, rb, seed, starts).map_err(|e| {
                let error = friq::Error::new(
                    friq::ErrorKind::Environment,
                    format!(
                        "judging a candidate on the executor failed: {}",
                        crate::session::describe(py, &e)
                    ),
                );
                if let Ok(mut f) = self.failure.lock() {
                    f.get_or_insert(e);
                }
                error
            })
        })
    }
}
