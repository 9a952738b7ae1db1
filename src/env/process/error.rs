//! What can go wrong with a process environment, each with what was sent, what came back and
//! the fix ([`ProcessError::fix`]). The caller adds the episode and the step.

use super::spec::Actions;
use super::wire::shown;
use crate::number::format as num;

/// The README section that documents the protocol, named in the fixes.
const PROTOCOL: &str = "README \"Environment protocol\"";

/// A process environment failed (README "Environment protocol").
///
/// ```
/// use friq::env::{ProcessError, StartFailure};
///
/// let e = ProcessError::Start {
///     command: "envy --fast".into(),
///     program: "envy".into(),
///     reason: StartFailure::NotFound,
/// };
/// assert_eq!(
///     e.to_string(),
///     "cannot start the environment process `envy --fast`: command not found"
/// );
/// assert!(!e.fix().is_empty());
/// let error: friq::Error = e.into();
/// assert_eq!(error.kind(), friq::ErrorKind::Environment);
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProcessError {
    /// The program could not be started.
    #[error("cannot start the environment process `{command}`: {reason}")]
    Start {
        /// The command line, long words shortened.
        command: String,
        /// The program (the first word).
        program: String,
        /// Why it did not start.
        reason: StartFailure,
    },
    /// The process ended (or closed its output) before replying.
    #[error(
        "the environment process `{command}` {status} instead of answering `{sent}`{tail}",
        tail = stderr_tail(.stderr)
    )]
    Died {
        /// The command line.
        command: String,
        /// The request it did not answer.
        sent: String,
        /// How it ended: `exited (exit status: 1)`, `was killed (signal: 9)`, ...
        status: String,
        /// The last lines it wrote to its standard error.
        stderr: Vec<String>,
    },
    /// No reply came within the timeout.
    #[error(
        "the environment process `{command}` did not answer `{sent}` within {} s",
        num(*.seconds)
    )]
    Timeout {
        /// The command line.
        command: String,
        /// The request it did not answer.
        sent: String,
        /// The timeout per reply, in seconds.
        seconds: f64,
    },
    /// The reply is not what the protocol asks for.
    #[error(
        "the environment process `{command}` answered `{sent}` with `{}`: {problem}",
        if *.problem == ReplyProblem::TooLong { format!("{line}…") } else { shown(.line) }
    )]
    Reply {
        /// The command line.
        command: String,
        /// The request.
        sent: String,
        /// The reply as read (cut in messages; only its start when it is too long).
        line: String,
        /// What is wrong with it.
        problem: ReplyProblem,
    },
    /// The environment observes another number of values than the rule-base has state
    /// dimensions.
    #[error(
        "the environment process `{command}` observes {observed} value{s}{names}, the rule-base has {found} state dimension{t}",
        s = plural(*.observed),
        t = plural(*.found),
        names = match .names {
            Some(n) => format!(" ({})", n.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")),
            None => String::new(),
        }
    )]
    Dimensions {
        /// The command line.
        command: String,
        /// The spec's `dims`.
        observed: usize,
        /// The spec's `names`, if given.
        names: Option<Vec<String>>,
        /// The rule-base's state dimension count.
        found: usize,
    },
    /// An action term is not a value the environment takes.
    #[error(
        "the environment process `{command}` does not take the action value {} (action term {index}, 0-based); it takes {allowed}",
        num(*.value)
    )]
    Action {
        /// The command line.
        command: String,
        /// The 0-based index of the value in the rule-base's action terms.
        index: usize,
        /// The action value.
        value: f64,
        /// What the environment takes.
        allowed: Actions,
    },
}

/// Why a program did not start.
///
/// ```
/// use friq::env::StartFailure;
///
/// assert_eq!(StartFailure::NotFound.to_string(), "command not found");
/// let missing = StartFailure::NoDirectory("envs".into());
/// assert_eq!(
///     missing.to_string(),
///     "the working directory `envs` does not exist"
/// );
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StartFailure {
    /// No such program on `PATH`, or no such file.
    #[error("command not found")]
    NotFound,
    /// The file is there but cannot be executed.
    #[error("`{0}` is not executable")]
    NotExecutable(String),
    /// The working directory is missing.
    #[error("the working directory `{0}` does not exist")]
    NoDirectory(String),
    /// The command line has no words.
    #[error("the command line is empty")]
    Empty,
    /// Any other operating-system error.
    #[error("{0}")]
    Other(String),
}

/// What is wrong with one reply.
///
/// ```
/// use friq::env::ReplyProblem;
///
/// let problem = ReplyProblem::ObsLength {
///     expected: 2,
///     found: 3,
/// };
/// assert_eq!(
///     problem.to_string(),
///     "`obs` has 3 values, the environment's spec says 2"
/// );
/// assert_eq!(
///     ReplyProblem::Missing("obs").to_string(),
///     "the field `obs` is missing"
/// );
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReplyProblem {
    /// The line does not parse as JSON.
    #[error("this is not JSON ({0})")]
    NotJson(String),
    /// The line holds `NaN` or `Infinity`, which JSON does not have.
    #[error("it holds `NaN` or `Infinity`, which are not JSON numbers")]
    NonFinite,
    /// The line is JSON but not an object.
    #[error("the reply must be one JSON object")]
    NotObject,
    /// The line is longer than a reply may be (1 MiB).
    #[error("the line is longer than 1 MiB ({} bytes)", super::wire::MAX_LINE)]
    TooLong,
    /// The line is not UTF-8.
    #[error("the line is not UTF-8 text")]
    NotUtf8,
    /// A required field is missing.
    #[error("the field `{0}` is missing")]
    Missing(&'static str),
    /// A field has the wrong type or value.
    #[error("`{field}` must be {expected}")]
    Invalid {
        /// The field, e.g. `terminated` or `obs[2]`.
        field: String,
        /// What it must be, e.g. `true or false`.
        expected: String,
    },
    /// `obs` has the wrong length.
    #[error("`obs` has {found} value{s}, the environment's spec says {expected}", s = plural(*.found))]
    ObsLength {
        /// The spec's `dims`.
        expected: usize,
        /// The reply's length.
        found: usize,
    },
    /// The environment reported an error itself (`{"error": "..."}`).
    #[error("the environment reports an error: {0}")]
    Refused(String),
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

/// The last lines of standard error, indented under the message.
fn stderr_tail(lines: &[String]) -> String {
    if lines.is_empty() {
        "; it wrote nothing to its standard error".to_owned()
    } else {
        let mut s = "; the last lines of its standard error:".to_owned();
        for l in lines {
            s.push_str("\n  | ");
            s.push_str(l);
        }
        s
    }
}

impl ProcessError {
    /// How to fix it, for the error's hint.
    pub fn fix(&self) -> String {
        match self {
            ProcessError::Start {
                program, reason, ..
            } => match reason {
                StartFailure::NotFound if program.contains('/') => format!(
                    "check the path `{program}`: a relative path starts at the rule file's folder"
                ),
                StartFailure::NotFound => format!(
                    "install `{program}` or give its full path; friq looks for it on `PATH` and does not use a shell"
                ),
                StartFailure::NotExecutable(_) => format!(
                    "make `{program}` executable (`chmod +x`) or run it through its interpreter, e.g. `python3 {program}`"
                ),
                StartFailure::NoDirectory(_) => {
                    "the environment runs in the rule file's folder, or in the folder its `environment process \"...\" in \"FOLDER\"` line names (relative to the rule file): edit or drop the `in` part, e.g. after moving the file".to_owned()
                }
                StartFailure::Empty => {
                    "write the program and its arguments: `environment process \"python3 env.py\"`".to_owned()
                }
                StartFailure::Other(_) => format!("check that `{program}` can be run"),
            },
            ProcessError::Died { .. } => format!(
                "the environment must answer every request with one line and exit only after `{{\"op\":\"close\"}}` or the end of its input ({PROTOCOL}); run the command by hand to see why it stopped"
            ),
            ProcessError::Timeout { .. } => {
                "the environment must answer every request with one line and flush it (Python: `print(json.dumps(reply), flush=True)`); if it is just slow, raise the `reply_timeout` setting".to_owned()
            }
            ProcessError::Reply { problem, .. } => problem.fix(),
            ProcessError::Dimensions { .. } => {
                "give the rule-base one `state` block per observed value, in the environment's order".to_owned()
            }
            ProcessError::Action { .. } => {
                "make every action term one of the values the environment takes (its `spec` reply)".to_owned()
            }
        }
    }
}

impl ReplyProblem {
    fn fix(&self) -> String {
        match self {
            ReplyProblem::NotJson(_) | ReplyProblem::NotObject | ReplyProblem::NotUtf8 => format!(
                "write exactly one JSON object per line on standard output and anything else (logs, debugging) on standard error ({PROTOCOL})"
            ),
            ReplyProblem::NonFinite => {
                "the environment computed a value that is not finite; check its dynamics (Python's `json.dumps` writes `NaN` for `float('nan')`)".to_owned()
            }
            ReplyProblem::TooLong => {
                "keep each reply on one line, below 1 MiB; leave large data out of `info`".to_owned()
            }
            ReplyProblem::Missing(_) | ReplyProblem::Invalid { .. } => format!(
                "`spec` replies `{{\"observation\":{{\"dims\":N}},\"action\":{{\"values\":[...]}}}}`, `reset` replies `{{\"obs\":[...]}}`, `step` replies `{{\"obs\":[...],\"reward\":R,\"terminated\":false,\"truncated\":false}}` ({PROTOCOL})"
            ),
            ReplyProblem::ObsLength { expected, .. } => format!(
                "every `obs` must have the {expected} value{} the `spec` reply announced",
                plural(*expected)
            ),
            ReplyProblem::Refused(_) => {
                "the environment did not accept the request; see its message".to_owned()
            }
        }
    }
}
