//! `friq env list` and `friq env serve NAME`: the built-in environments, and serving them over
//! the process protocol (README "Environment protocol").

use std::sync::Arc;

use friq::env::{self, Builtin, ModelSession, StateGrid};
use friq::unstable::env::process::{ProcessSpec, serve};

/// The built-in environments: list them, or serve one to another program.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Subcommand)]
enum Command {
    List(ListArgs),
    Serve(ServeArgs),
}

/// List every built-in environment with its state dimensions, actions, default start and
/// reward, and the mean reward that counts as solved where the environment declares one.
#[derive(clap::Args)]
struct ListArgs {
    /// Text, or JSON for scripts.
    #[arg(long, short, value_enum, default_value = "text")]
    format: ListFormat,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum ListFormat {
    Text,
    Json,
}

/// Serve a built-in environment over the process protocol on standard input and output:
/// one JSON request per line, one reply per request (README "Environment protocol").
///
/// Replies carry `state`. A request that cannot be served gets `{"error":"..."}` and serving
/// goes on; `{"op":"close"}` or the end of the input ends it with exit code 0.
#[derive(clap::Args)]
struct ServeArgs {
    /// The environment (see `friq env list`).
    name: String,
}

pub fn run(args: Args) -> super::Outcome {
    match args.command {
        Command::List(a) => list(a.format)?,
        Command::Serve(a) => serve_builtin(&a.name)?,
    }
    Ok(super::SUCCESS)
}

fn list(format: ListFormat) -> Result<(), friq::Error> {
    let text = match format {
        ListFormat::Text => list_text(),
        ListFormat::Json => {
            let list: Vec<serde_json::Value> = env::builtins().map(builtin_json).collect();
            let mut text = serde_json::to_string_pretty(&list).expect("JSON values serialise");
            text.push('\n');
            text
        }
    };
    super::print(&text)
}

fn list_text() -> String {
    let mut out = String::new();
    for b in env::builtins() {
        let s = b.shape();
        out.push_str(&format!(
            "{} ({})\n  state    {} dimensions: {}\n  actions  {}\n  start    {}\n  reward   {}\n",
            s.name,
            s.doc(),
            s.states.len(),
            s.states.join(", "),
            actions_text(b),
            s.start,
            s.reward
        ));
        if let Some(t) = s.threshold {
            out.push_str(&format!(
                "  solved   a mean reward of at least {} per episode\n",
                friq::unstable::number::format(t)
            ));
        }
    }
    out
}

/// "the indices 0, 1 and 2" for a discrete preset (what `env serve` accepts), else "from -1 to 1".
fn actions_text(b: &Builtin) -> String {
    match b.action_count() {
        Some(n) => {
            let indices: Vec<String> = (0..n).map(|i| i.to_string()).collect();
            let (last, rest) = indices.split_last().expect("a preset has actions");
            format!("the indices {} and {last}", rest.join(", "))
        }
        None => {
            let (low, high) = b.shape().actions;
            format!(
                "from {} to {}",
                friq::unstable::number::format(low),
                friq::unstable::number::format(high)
            )
        }
    }
}

fn builtin_json(b: &Builtin) -> serde_json::Value {
    let s = b.shape();
    serde_json::json!({
        "name": s.name,
        "section": s.section,
        "states": s.states,
        "actions": match b.action_count() {
            Some(n) => serde_json::json!({ "values": (0..n).collect::<Vec<usize>>() }),
            None => serde_json::json!({ "low": s.actions.0, "high": s.actions.1 }),
        },
        "start": s.start,
        "reward": s.reward,
        "reward_threshold": s.threshold,
    })
}

fn serve_builtin(name: &str) -> Result<(), friq::Error> {
    let (mut session, spec) = builtin(name)?;
    let stdin = std::io::stdin().lock();
    let stdout = std::io::stdout().lock();
    serve(&mut *session, &spec, stdin, stdout)
        .map_err(|e| friq::Error::from_io(format!("cannot serve environment `{name}`: {e}"), e))
}

/// A session of the built-in `name` (its own starts; a seed reaches its `reset`) and its spec.
fn builtin(name: &str) -> Result<(Box<dyn env::Session>, ProcessSpec), friq::Error> {
    let unknown = |e: env::EnvError| friq::Error::new(friq::ErrorKind::UnknownName, e.to_string());
    let b = env::builtin(name).ok_or_else(|| unknown(env::EnvError::unknown(name)))?;
    let shape = b.shape();
    let spec = ProcessSpec {
        dims: shape.states.len(),
        names: Some(shape.states.iter().map(|s| (*s).to_owned()).collect()),
        actions: b.actions(),
        reward_threshold: shape.threshold,
    };
    // The Gymnasium-exact presets: their own seeded sessions, actions by index (or the force).
    if let Some(session) = b.session() {
        return Ok((session, spec));
    }
    // Serving hands out raw states; the grids only matter to the quantiser, never called here.
    let grids = vec![
        StateGrid {
            values: vec![0.0],
            step: 1.0,
        };
        shape.states.len()
    ];
    let model = b.model(&grids, friq::model::Compat::Reference);
    let env: Arc<dyn env::Environment> = model
        .expect("a built-in is a preset or a model")
        .map_err(unknown)?
        .into();
    let session = Box::new(ModelSession::new(env, Vec::new()).map_err(unknown)?);
    Ok((session, spec))
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_builtin_is_listed_with_start_and_reward() {
        let text = super::list_text();
        for shape in friq::env::builtins().map(friq::env::Builtin::shape) {
            assert!(
                text.contains(&format!("{} ({})\n", shape.name, shape.doc())),
                "{text}"
            );
        }
        assert!(
            text.contains("cartpole (docs/friq-spec.md 4.1)\n"),
            "{text}"
        );
        assert!(text.contains("pong (docs/pong.md)\n"), "{text}");
        assert!(text.contains("start    x = -0.5, v = 0\n"), "{text}");
        assert_eq!(text.matches("  reward   ").count(), friq::env::NAMES.len());
    }

    #[test]
    fn discrete_presets_list_their_action_indices() {
        let text = super::list_text();
        assert!(text.contains("actions  the indices 0 and 1\n"), "{text}");
        assert!(text.contains("actions  the indices 0, 1 and 2\n"), "{text}");
        assert!(text.contains("actions  from -1 to 1\n"), "{text}");
        let cartpole = friq::env::builtin("CartPole-v1").unwrap();
        assert_eq!(
            super::builtin_json(cartpole)["actions"],
            serde_json::json!({ "values": [0, 1] })
        );
    }
}
