//! Environments in other programs: `environment process "COMMAND ARGS"` runs one as a child
//! process speaking JSON Lines on its standard input and output (README "Environment
//! protocol"), one request per line, one reply per request:
//!
//! | friq sends | the environment replies |
//! |---|---|
//! | `{"op":"spec"}` | `{"observation":{"dims":N,"names":[...]},"action":{"values":[...]}}` or `"action":{"low":L,"high":H}` |
//! | `{"op":"reset","seed":S}` | `{"obs":[...]}`; `S` is an integer, or `null` for the default start |
//! | `{"op":"step","action":A}` | `{"obs":[...],"reward":R,"terminated":T,"truncated":U}` |
//! | `{"op":"close"}` | nothing; the process exits |
//!
//! Any reply may carry `"state":[...]` (shown in traces) and `"info":{}` (ignored). A spec with
//! `"restore":true` promises that `state` is everything the environment needs to go on:
//! friq may then send `{"op":"restore","state":[...],"steps":K}` (a `state` it sent, `K` the
//! steps since that episode's reset), and the environment replies `{}` once it stands there
//! (forward selection resumes episodes from recorded states, [`Session::restore`]);
//! `{"error":"..."}` is the environment refusing a request. Every way a process can fail (not
//! starting, dying, hanging past the timeout, writing something else) is a [`ProcessError`]
//! naming the request and the reply; after one, the session answers every call with the same
//! error.

use std::io::Write;
use std::path::Path;
use std::time::Duration;

use serde_json::{Map, Value};

use super::{EnvError, Session, StepOutcome};

mod argv;
mod child;
mod error;
mod reply;
pub(crate) mod serve;
mod spec;
pub(crate) mod wire;

pub use error::{ProcessError, ReplyProblem, StartFailure};
pub use spec::{Actions, ProcessSpec};

use child::{Running, Waited};
use wire::Line;

/// How long a process may take to exit after `close` before it is killed.
const CLOSE_GRACE: Duration = Duration::from_secs(2);

/// How long a process that closed its output may take to exit, for its exit status.
const EXIT_GRACE: Duration = Duration::from_millis(500);

/// A running process environment (see the module docs). Dropping it sends `close` and reaps
/// the child, killing it after a grace period.
#[derive(Debug)]
pub struct Process {
    /// The command line, for messages.
    command: String,
    running: Running,
    timeout: Duration,
    spec: ProcessSpec,
    /// The last reply's `state`, when it had one.
    state: Option<Vec<f64>>,
    /// Whether the spec said `"restore":true`.
    restore: bool,
    /// Steps since the last reset (a snapshot's first number).
    steps: usize,
    /// The request being sent, reused.
    request: String,
    /// The first failure; every later call returns it.
    failed: Option<ProcessError>,
}

impl Process {
    /// Starts `argv` (program and arguments, see [`crate::env::command::split`]) in the folder `dir`, asks for
    /// its spec and checks the reply. `timeout` bounds the wait for every reply, the first
    /// included.
    ///
    /// # Errors
    /// [`ProcessError::Start`], or the failure of the `spec` exchange.
    pub fn spawn(argv: &[String], dir: &Path, timeout: Duration) -> Result<Process, EnvError> {
        let command = argv::display(argv);
        let Some(program) = argv.first() else {
            return Err(ProcessError::Start {
                command,
                program: String::new(),
                reason: StartFailure::Empty,
            }
            .into());
        };
        let running = Running::spawn(argv, dir).map_err(|reason| ProcessError::Start {
            command: command.clone(),
            program: program.clone(),
            reason,
        })?;
        let mut process = Process {
            command,
            running,
            timeout,
            spec: ProcessSpec {
                dims: 0,
                names: None,
                actions: Actions::Values(Vec::new()),
                reward_threshold: None,
            },
            state: None,
            restore: false,
            steps: 0,
            request: String::new(),
            failed: None,
        };
        process.request.push_str(r#"{"op":"spec"}"#);
        let (line, reply) = process.exchange()?;
        process.spec = ProcessSpec::from_reply(&reply).map_err(|p| process.fail_reply(line, p))?;
        process.restore = reply.get("restore") == Some(&Value::Bool(true));
        Ok(process)
    }

    /// What the environment announced.
    pub fn spec(&self) -> &ProcessSpec {
        &self.spec
    }

    /// The command line, as messages show it.
    pub fn command(&self) -> &str {
        &self.command
    }

    /// Checks the spec against a rule-base (see [`ProcessSpec::check_fit`]).
    ///
    /// # Errors
    /// [`ProcessError::Dimensions`] or [`ProcessError::Action`].
    pub fn check_fit(&self, state_dims: usize, actions: &[f64]) -> Result<(), EnvError> {
        Ok(self.spec.check_fit(&self.command, state_dims, actions)?)
    }

    /// Sends `self.request` and returns the reply line and object. Any failure is kept in
    /// `failed`.
    fn exchange(&mut self) -> Result<(String, Map<String, Value>), ProcessError> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        let result = self.send().and_then(|()| self.receive());
        if let Err(e) = &result {
            self.failed = Some(e.clone());
        }
        result
    }

    /// Writes the request line. A closed pipe means the process died.
    fn send(&mut self) -> Result<(), ProcessError> {
        self.request.push('\n');
        let written = match self.running.stdin.as_mut() {
            Some(stdin) => stdin
                .write_all(self.request.as_bytes())
                .and_then(|()| stdin.flush()),
            None => Err(std::io::ErrorKind::BrokenPipe.into()),
        };
        self.request.pop();
        written.map_err(|_| self.died())
    }

    /// Waits for the reply line and parses it.
    fn receive(&mut self) -> Result<(String, Map<String, Value>), ProcessError> {
        let problem = match self.running.next_line(self.timeout) {
            Waited::TimedOut => {
                return Err(ProcessError::Timeout {
                    command: self.command.clone(),
                    sent: self.request.clone(),
                    seconds: self.timeout.as_secs_f64(),
                });
            }
            Waited::Line(Line::Eof) => return Err(self.died()),
            Waited::Line(Line::Text(text)) => match reply::parse(&text) {
                Ok(map) => return Ok((text, map)),
                Err(p) => (text, p),
            },
            Waited::Line(Line::TooLong(head)) => {
                (head.chars().take(80).collect(), ReplyProblem::TooLong)
            }
            Waited::Line(Line::NotUtf8(text)) => (text, ReplyProblem::NotUtf8),
        };
        Err(self.reply_error(problem.0, problem.1))
    }

    /// The process ended: its status and last standard-error lines.
    fn died(&mut self) -> ProcessError {
        let (status, stderr) = self.running.ended(EXIT_GRACE);
        ProcessError::Died {
            command: self.command.clone(),
            sent: self.request.clone(),
            status,
            stderr,
        }
    }

    fn reply_error(&self, line: String, problem: ReplyProblem) -> ProcessError {
        ProcessError::Reply {
            command: self.command.clone(),
            sent: self.request.clone(),
            line,
            problem,
        }
    }

    /// A parsed reply that does not hold what the request asks for; kept in `failed`.
    fn fail_reply(&mut self, line: String, problem: ReplyProblem) -> EnvError {
        let e = self.reply_error(line, problem);
        self.failed = Some(e.clone());
        e.into()
    }

    /// Reads the optional `state` of a reply.
    fn read_state(&mut self, reply: &Map<String, Value>) -> Result<(), ReplyProblem> {
        if reply.get("state").is_none_or(Value::is_null) {
            self.state = None;
            return Ok(());
        }
        let state = self.state.get_or_insert_with(Vec::new);
        reply::numbers(reply, "state", state)
    }

    /// Reads a `step` reply.
    fn read_step(
        &mut self,
        reply: &Map<String, Value>,
        obs: &mut [f64],
    ) -> Result<StepOutcome, ReplyProblem> {
        self.read_obs(reply, obs)?;
        let outcome = StepOutcome {
            reward: reply::required_number(reply, "reward")?,
            terminated: reply::flag(reply, "terminated")?,
            truncated: reply::flag(reply, "truncated")?,
        };
        self.read_state(reply)?;
        Ok(outcome)
    }

    /// Copies the reply's `obs` into `obs`, which must have the spec's length.
    fn read_obs(&self, reply: &Map<String, Value>, obs: &mut [f64]) -> Result<(), ReplyProblem> {
        if obs.len() != self.spec.dims {
            // The caller skipped `check_fit`: the spec's count is what the reply is checked
            // against, the caller's buffer cannot take it.
            return Err(ReplyProblem::ObsLength {
                expected: self.spec.dims,
                found: obs.len(),
            });
        }
        reply::observation(reply, obs)
    }
}

impl Session for Process {
    fn observation_dims(&self) -> usize {
        self.spec.dims
    }

    fn reward_threshold(&self) -> Option<f64> {
        self.spec.reward_threshold
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError> {
        self.request.clear();
        match seed {
            Some(s) => self
                .request
                .push_str(&format!(r#"{{"op":"reset","seed":{s}}}"#)),
            None => self.request.push_str(r#"{"op":"reset","seed":null}"#),
        }
        let (line, reply) = self.exchange()?;
        let read = self
            .read_obs(&reply, obs)
            .and_then(|()| self.read_state(&reply));
        self.steps = 0;
        read.map_err(|p| self.fail_reply(line, p))
    }

    fn step(&mut self, action: f64, obs: &mut [f64]) -> Result<StepOutcome, EnvError> {
        // The environment's own value for the term (`-0.4` for `-0.3999999999999999`).
        let action = self.spec.actions.resolve(action).unwrap_or(action);
        self.request.clear();
        // `{}` writes the shortest round-trip form, whole numbers without a fraction (`1`),
        // so a discrete environment can index with the value.
        self.request
            .push_str(&format!(r#"{{"op":"step","action":{action}}}"#));
        let (line, reply) = self.exchange()?;
        self.steps += 1;
        match self.read_step(&reply, obs) {
            Ok(outcome) => Ok(outcome),
            Err(p) => Err(self.fail_reply(line, p)),
        }
    }

    fn state(&self) -> Option<&[f64]> {
        self.state.as_deref()
    }

    /// With `"restore":true` and a `state` in the last reply: the steps since the reset, then
    /// that state.
    fn snapshot(&self, out: &mut Vec<f64>) -> bool {
        out.clear();
        let Some(state) = self.state.as_deref().filter(|_| self.restore) else {
            return self.restore;
        };
        out.push(self.steps as f64);
        out.extend_from_slice(state);
        true
    }

    /// Sends `restore` with the snapshot's state and steps; `false` when the environment
    /// cannot take it (then the session has failed, and says so on its next request).
    fn restore(&mut self, snapshot: &[f64]) -> bool {
        let Some((&steps, state)) = snapshot.split_first().filter(|_| self.restore) else {
            return false;
        };
        let numbers: Vec<String> = state.iter().map(|v| format!("{v:?}")).collect();
        self.request.clear();
        self.request.push_str(&format!(
            r#"{{"op":"restore","state":[{}],"steps":{}}}"#,
            numbers.join(","),
            steps as usize
        ));
        if self.exchange().is_err() {
            return false;
        }
        self.state = Some(state.to_vec());
        self.steps = steps as usize;
        true
    }
}

impl Drop for Process {
    fn drop(&mut self) {
        if self.failed.is_some() {
            // A process that failed may not be listening: stop it at once.
            self.running.kill();
            return;
        }
        if let Some(mut stdin) = self.running.stdin.take() {
            let _ = stdin.write_all(b"{\"op\":\"close\"}\n");
            // Dropping the pipe ends the input, so a loop over lines ends too.
        }
        if self.running.wait(CLOSE_GRACE).is_none() {
            self.running.kill();
        }
    }
}
