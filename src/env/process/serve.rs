//! The other end of the protocol: serving a [`Session`] to another program (`friq env serve
//! NAME`), so that other tools and languages can drive friq's environments.
//!
//! Replies carry `state`. A request that cannot be served gets `{"error":"..."}` and the
//! session goes on; the end of the input or `{"op":"close"}` ends it.

use std::io::{self, BufRead, Write};

use serde::Serialize;
use serde_json::{Map, Value};

use super::spec::ProcessSpec;
use super::wire::{self, Line};
use crate::env::Session;

/// The requests the protocol knows.
const OPS: [&str; 4] = ["spec", "reset", "step", "close"];

/// Serves `session`, which `spec` describes, reading requests from `input` and writing one
/// reply line per request to `output` (flushed), until the end of the input or `close`.
///
/// # Errors
/// Reading the input or writing the output failed.
pub fn serve(
    session: &mut dyn Session,
    spec: &ProcessSpec,
    mut input: impl BufRead,
    mut output: impl Write,
) -> io::Result<()> {
    let mut server = Server {
        session,
        spec,
        obs: vec![0.0; spec.dims],
        episode: Episode::NotStarted,
        out: Vec::new(),
    };
    let mut buf = Vec::new();
    loop {
        let request = match wire::read_line(&mut input, &mut buf, wire::MAX_LINE)? {
            Line::Eof => return Ok(()),
            Line::Text(t) => t,
            Line::NotUtf8(_) => {
                server.refuse("the request is not UTF-8 text".to_owned());
                server.flush(&mut output)?;
                continue;
            }
            Line::TooLong(_) => {
                wire::skip_line(&mut input)?;
                server.refuse(format!(
                    "the request is longer than {} bytes",
                    wire::MAX_LINE
                ));
                server.flush(&mut output)?;
                continue;
            }
        };
        if request.trim().is_empty() {
            continue;
        }
        if server.answer(&request) == Served::Closed {
            return Ok(());
        }
        server.flush(&mut output)?;
    }
}

/// Where the episode is.
#[derive(Clone, Copy, PartialEq)]
enum Episode {
    NotStarted,
    Running,
    /// `terminated` was reported: the task is over until the next `reset`.
    Ended,
}

#[derive(PartialEq)]
enum Served {
    Replied,
    Closed,
}

struct Server<'a> {
    session: &'a mut dyn Session,
    spec: &'a ProcessSpec,
    obs: Vec<f64>,
    episode: Episode,
    /// The reply being written.
    out: Vec<u8>,
}

#[derive(Serialize)]
struct ResetReply<'a> {
    obs: &'a [f64],
    state: &'a [f64],
}

#[derive(Serialize)]
struct StepReply<'a> {
    obs: &'a [f64],
    reward: f64,
    terminated: bool,
    truncated: bool,
    state: &'a [f64],
}

impl Server<'_> {
    /// Answers one request line into `self.out`.
    fn answer(&mut self, request: &str) -> Served {
        let map = match serde_json::from_str::<Value>(request) {
            Ok(Value::Object(m)) => m,
            Ok(_) => return self.refuse("the request must be one JSON object".to_owned()),
            Err(e) => return self.refuse(format!("the request is not JSON ({e})")),
        };
        let op = match map.get("op") {
            Some(Value::String(op)) => op.as_str(),
            Some(_) => return self.refuse("`op` must be a string".to_owned()),
            None => {
                return self.refuse(format!(
                    "the request has no `op`; known ops: {}",
                    OPS.join(", ")
                ));
            }
        };
        match op {
            "spec" => {
                let reply = self.spec.to_reply();
                self.write(&reply)
            }
            "reset" => self.reset(&map),
            "step" => self.step(&map),
            "close" => Served::Closed,
            other => {
                let hint = match crate::error::did_you_mean(other, OPS) {
                    Some(s) => format!(" (did you mean `{s}`?)"),
                    None => String::new(),
                };
                self.refuse(format!(
                    "unknown op `{other}`; known ops: {}{hint}",
                    OPS.join(", ")
                ))
            }
        }
    }

    fn reset(&mut self, request: &Map<String, Value>) -> Served {
        let seed = match request.get("seed") {
            None | Some(Value::Null) => None,
            Some(v) => match v.as_u64() {
                Some(s) => Some(s),
                None => {
                    return self.refuse(format!(
                        "`seed` must be a whole number from 0 to {} or null, not `{v}`",
                        u64::MAX
                    ));
                }
            },
        };
        if let Err(e) = self.session.reset(seed, &mut self.obs) {
            return self.refuse(e.to_string());
        }
        self.episode = Episode::Running;
        let reply = ResetReply {
            obs: &self.obs,
            state: self.session.state().unwrap_or(&self.obs),
        };
        serde_json::to_writer(&mut self.out, &reply).expect("numbers and lists serialise");
        Served::Replied
    }

    fn step(&mut self, request: &Map<String, Value>) -> Served {
        match self.episode {
            Episode::NotStarted => {
                return self.refuse("send `reset` before the first `step`".to_owned());
            }
            Episode::Ended => {
                return self.refuse(
                    "the episode has ended (`terminated` was true); send `reset` to start another"
                        .to_owned(),
                );
            }
            Episode::Running => {}
        }
        let action = match request.get("action").map(|a| (a, a.as_f64())) {
            None => return self.refuse("the step has no `action`".to_owned()),
            Some((_, Some(a))) if self.spec.actions.resolve(a).is_some() => a,
            Some((v, _)) => {
                return self.refuse(format!("`action` must be {}, not `{v}`", self.spec.actions));
            }
        };
        let outcome = match self.session.step(action, &mut self.obs) {
            Ok(o) => o,
            Err(e) => return self.refuse(e.to_string()),
        };
        if outcome.terminated {
            self.episode = Episode::Ended;
        }
        let reply = StepReply {
            obs: &self.obs,
            reward: outcome.reward,
            terminated: outcome.terminated,
            truncated: outcome.truncated,
            state: self.session.state().unwrap_or(&self.obs),
        };
        serde_json::to_writer(&mut self.out, &reply).expect("numbers and lists serialise");
        Served::Replied
    }

    /// An `{"error": message}` reply.
    fn refuse(&mut self, message: String) -> Served {
        self.write(&serde_json::json!({ "error": message }))
    }

    fn write(&mut self, reply: &Value) -> Served {
        serde_json::to_writer(&mut self.out, reply).expect("a JSON value serialises");
        Served::Replied
    }

    /// Writes the reply and its newline, and flushes.
    fn flush(&mut self, output: &mut impl Write) -> io::Result<()> {
        self.out.push(b'\n');
        output.write_all(&self.out)?;
        self.out.clear();
        output.flush()
    }
}
