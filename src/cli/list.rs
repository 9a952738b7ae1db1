//! `friq list strategies`: what friq offers, with one line each.

use friq::Strategy;

/// List the reduction strategies: number (as in docs/friq-spec.md 5), name, whether the result is
/// deterministic, and what the strategy does.
#[derive(clap::Args)]
pub struct Args {
    /// What to list.
    what: What,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum What {
    /// The reduction strategies of `friq reduce --strategy`.
    Strategies,
}

pub fn run(args: Args) -> super::Outcome {
    let text = match args.what {
        What::Strategies => strategies(),
    };
    super::print(&text)?;
    Ok(super::SUCCESS)
}

/// The strategy table.
fn strategies() -> String {
    let width = Strategy::EVERY
        .iter()
        .map(|s| s.name().len())
        .max()
        .unwrap_or(0);
    let mut out = String::new();
    for s in Strategy::EVERY {
        let kind = if s.deterministic() {
            "deterministic"
        } else {
            "seeded"
        };
        out.push_str(&format!(
            "{:>2}  {:width$}  {kind:13}  {}\n",
            s.number(),
            s.name(),
            s.description()
        ));
    }
    out.push_str(
        "\nseeded: k-means with a random start from the `seed` setting; the same seed gives the \
         same result.\n",
    );
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_strategy_is_listed_once_with_its_number() {
        let text = super::strategies();
        assert!(text.starts_with(" 1  min-q "));
        assert!(text.contains("\n22  cluster-hierarchical "));
        assert_eq!(text.matches("seeded  ").count(), 8);
    }
}
