//! Where a rule-base runs: its `environment` line (README "The file format").

use std::fmt;
use std::path::PathBuf;

/// The `environment` line of a rule file.
///
/// ```
/// use friq::model::EnvironmentDecl;
///
/// let decl = EnvironmentDecl::parse("process \"python3 corridor.py\"").expect("a declaration");
/// assert_eq!(decl.target(), "python3 corridor.py");
/// assert_eq!(decl.builtin(), None);
/// assert_eq!(decl.to_string(), "process \"python3 corridor.py\"");
/// let rb = friq::load("rulebases/pong.frb".as_ref())?;
/// assert_eq!(rb.environment, Some(EnvironmentDecl::Builtin("pong".into())));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum EnvironmentDecl {
    /// `environment NAME`: a built-in environment (`friq env list`).
    Builtin(String),
    /// `environment process "COMMAND ARGS"`: a program speaking friq's JSON Lines protocol
    /// (README "Environment protocol"), started in the rule file's folder.
    Process {
        /// The command line, split as a shell would (without a shell) when it starts.
        command: String,
        /// The folder the process starts in, as the file writes it after `in` (relative to
        /// the file's folder); `None` is the file's folder itself.
        folder: Option<String>,
        /// That folder resolved against the file's folder when the file was loaded (`None`:
        /// the current folder). Not part of the text.
        dir: Option<PathBuf>,
    },
    /// `environment gymnasium "ID"`: a Gymnasium task through friq's bridge.
    Gymnasium(String),
}

impl EnvironmentDecl {
    /// The built-in's name, the command line or the Gymnasium id.
    pub fn target(&self) -> &str {
        match self {
            EnvironmentDecl::Builtin(s)
            | EnvironmentDecl::Process { command: s, .. }
            | EnvironmentDecl::Gymnasium(s) => s,
        }
    }

    /// The built-in's name, if it names a built-in.
    pub fn builtin(&self) -> Option<&str> {
        match self {
            EnvironmentDecl::Builtin(s) => Some(s),
            _ => None,
        }
    }

    /// Parses what follows `environment` on the line (the [`fmt::Display`] form): `NAME`,
    /// `process "COMMAND"` or `gymnasium "ID"`, with the quoted part as a JSON string.
    pub fn parse(text: &str) -> Option<EnvironmentDecl> {
        let text = text.trim();
        let quoted = |rest: &str| serde_json::from_str::<String>(rest.trim()).ok();
        if let Some(rest) = text.strip_prefix("process ") {
            let (command, folder) = match rest.split_once(" in ") {
                Some((c, f)) => (quoted(c)?, Some(quoted(f)?)),
                None => (quoted(rest)?, None),
            };
            return Some(EnvironmentDecl::Process {
                command,
                folder,
                dir: None,
            });
        }
        if let Some(rest) = text.strip_prefix("gymnasium ") {
            return quoted(rest).map(EnvironmentDecl::Gymnasium);
        }
        let ident = !text.is_empty()
            && text
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && text
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        ident.then(|| EnvironmentDecl::Builtin(text.to_owned()))
    }
}

/// What follows `environment` in a rule file.
impl fmt::Display for EnvironmentDecl {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let quote = |s: &str| serde_json::to_string(s).unwrap_or_default();
        match self {
            EnvironmentDecl::Builtin(name) => f.write_str(name),
            EnvironmentDecl::Process {
                command, folder, ..
            } => {
                write!(f, "process {}", quote(command))?;
                match folder {
                    Some(folder) => write!(f, " in {}", quote(folder)),
                    None => Ok(()),
                }
            }
            EnvironmentDecl::Gymnasium(id) => write!(f, "gymnasium {}", quote(id)),
        }
    }
}

/// Where episodes of a state dimension start: `start V` or `start LOW .. HIGH` in the file,
/// `--start NAME=V` or `NAME=LOW..HIGH` on the command line.
///
/// ```
/// use friq::model::Start;
///
/// let mut rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// rb.states[0].start = Some(Start::Uniform { low: -1.5, high: 1.5 });
/// rb.states[2].start = Some(Start::Fixed(0.0));
/// assert!(friq::print(&rb).contains("start -1.5 .. 1.5"));
/// assert_eq!(Start::Fixed(0.25).to_string(), "0.25");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    /// Always this value.
    Fixed(f64),
    /// Drawn uniformly from `[low, high)` with the run's seeded start generator.
    Uniform {
        /// The smallest value.
        low: f64,
        /// The bound the values stay below (or `low` itself when they are equal).
        high: f64,
    },
}

impl fmt::Display for Start {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use crate::number::format as num;
        match *self {
            Start::Fixed(v) => f.write_str(&num(v)),
            Start::Uniform { low, high } => write!(f, "{} .. {}", num(low), num(high)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn environment_lines_round_trip() {
        for d in [
            EnvironmentDecl::Builtin("cartpole".into()),
            EnvironmentDecl::Builtin("CartPole-v1".into()),
            EnvironmentDecl::Process {
                command: "python3 \"my env.py\" --fast".into(),
                folder: None,
                dir: None,
            },
            EnvironmentDecl::Process {
                command: "python3 env.py".into(),
                folder: Some("../envs".into()),
                dir: None,
            },
            EnvironmentDecl::Gymnasium("CartPole-v1".into()),
        ] {
            assert_eq!(EnvironmentDecl::parse(&d.to_string()), Some(d));
        }
        assert_eq!(EnvironmentDecl::parse("process python3"), None);
        assert_eq!(EnvironmentDecl::parse("two words"), None);
    }
}
