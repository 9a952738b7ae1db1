//! The machinery behind the library: what friq's own tools reach into.
//!
//! The `friq` command (the binary target), `friq bench`, the benchmarks in `benches/`, the
//! tests in `tests/` and the Python package use these stages directly: the FIVE engine, the
//! learner and its evaluator, the reduction frame and its oracle, the environments' own
//! dynamics, the writers of the output layer. They are public so that those tools need no
//! back door, and unstable: they change with the stages, without notice. A program that
//! trains, reduces, reports or judges rule-bases uses the rest of the crate ([`crate::workflow`],
//! [`crate::inference`], [`crate::env`], ...), which keeps its promises.
//!
//! Each module here is one stage, under the name of the private module it opens; every item
//! is reachable at exactly one public path (an item of the stable surface is not repeated
//! here).

/// The FIVE engine (docs/friq-spec.md 2): universes, scaling functions, vague environments,
/// the rule base and its Shepard interpolation.
pub mod five {
    pub use crate::five::power::pow;
    pub use crate::five::{
        ActionSet, Breakpoints, DONT_CARE, Engine, FiveError, Hit, MAX_UNIVERSE_LEN, Sampling,
        ScalingFunction, ScalingPoint, SnapPath, SnappedPoint, Universe, VagueEnv, VeMode,
        Workspace, first_max, merge_samples, merge_value, power_limit, shepard_scaled,
    };
}

/// FRIQ-learning (docs/friq-spec.md 3): the problem a rule-base describes, the learner and
/// parallel agents, the weight cache, greedy evaluation and replay.
pub mod learn {
    pub use crate::learn::{
        AppliedOverride, Backend, Construction, Evaluator, Failure, InsertionGrids, Learner,
        OutOfRange, Problem, ProblemBuilder, QCache, Rules, StepRecord, Stopped, Team, Trajectory,
        agent_seed, apply_overrides, check_dimensions, evaluate, resolution, train,
    };
}

/// How generated controllers compute: the power and the single-precision model with its
/// bounds (`friq codegen`).
pub mod codegen {
    pub use crate::codegen::power::{GENERAL_TOLERANCE, MAX_EXACT, Power};
    pub use crate::codegen::single::{Single, Tolerance};
}

/// Rule-base reduction (docs/friq-spec.md 5): the frame, the oracle that runs candidates,
/// the rule list with identities, and removing unused dimensions.
pub mod reduce {
    pub use crate::reduce::{
        EpisodeOracle, Oracle, Pruned, TrialObserver, remove_unused, run, run_all,
    };
}

/// The rule-base language below [`crate::load`] and [`crate::print`]: its pieces in
/// canonical form, and `--set` assignments.
pub mod language {
    pub use crate::language::{
        Named, Span, Spans, ValueSpan, parse_assignment_in, print_fuzzy_set, print_position,
        print_rule, print_scaling, print_universe, print_value, quote_name, quote_string,
    };
}

/// A rule file read and checked, with the spans of its items for editors (`friq lsp`).
pub mod check {
    pub use crate::check::parse_located;
}

/// Greedy episodes step by step (`friq run`, rule usage).
pub mod evaluation {
    pub use crate::evaluation::{OnStep, traced_episodes};
}

/// Numbers as friq writes and reads them.
pub mod number {
    pub use crate::number::{display_column, display_number, format, parse, thousands};
}

/// Rule usage in one greedy episode (docs/friq-spec.md 6).
pub mod usage {
    pub use crate::usage::{Usage, measure};
}

/// The input layer: files read within a size limit, and noted as inputs of the running
/// command so that no output replaces them.
pub mod input {
    pub use crate::input::{Kind, MAX_DOCUMENT_BYTES, MAX_TABLE_BYTES, note_inputs, read_text};
}

/// The output layer: files written whole or not at all, sets of files replaced as a set,
/// outputs that are never inputs.
pub mod output {
    pub use crate::output::{
        Outputs, StagedSet, is_leftover, refuse_folder, refuse_inputs, rewrite, write_atomic,
        write_or_stdout,
    };
    pub use crate::workflow::output::prepare_file;
}

/// The pipeline's steps short of their writes: a command that writes more files with them
/// adds them to the same set.
pub mod workflow {
    pub use crate::workflow::reduce::reduce_unwritten;
}

/// Messages in friq's style: lists of names and "did you mean".
pub mod text {
    pub use crate::error::{did_you_mean, list_joined, list_words, render_capped};
}

/// The environments' own machinery: the benchmarks' constants and reference grids, the
/// Gymnasium-exact dynamics and their seeding, the process protocol's pieces.
pub mod env {
    /// Cart-pole's constants (docs/friq-spec.md 4.1).
    pub mod cartpole {
        pub use crate::env::cartpole::{FORCE_SCALE, START, STATE_DIMS, TAU, reference_grids};
    }

    /// Mountain car's constants (docs/friq-spec.md 4.2).
    pub mod mountaincar {
        pub use crate::env::mountaincar::{START, STATE_DIMS, reference_grids};
    }

    /// Acrobot's constants (docs/friq-spec.md 4.3).
    pub mod acrobot {
        pub use crate::env::acrobot::{DT, Goal, START, STATE_DIMS, SUB_STEPS, reference_grids};
    }

    /// Pong's constants (docs/pong.md).
    pub mod pong {
        pub use crate::env::pong::{
            HEIGHT, MIDDLE, MISS_REWARD, PADDLE_HALF, PADDLE_REACH, PADDLE_SPEED, RALLY_STEPS,
            RETURN_REWARD, RETURN_SPEED, ROUND_TRIP, START, STATE_DIMS, TRACKING_GAIN,
        };
    }

    /// The file's grid as data.
    pub mod grid {
        pub use crate::env::grid::SnapAxis;
    }

    /// Command lines as `environment process "..."` gives them.
    pub mod command {
        pub use crate::env::command::split;
    }

    pub use crate::env::model::starts_fixed;

    /// Gymnasium 1.4.0's classic-control tasks, reimplemented bit for bit
    /// (docs/gymnasium.md), and numpy's seeding.
    pub mod gymnasium {
        pub use crate::env::gymnasium::seeding;
        pub use crate::env::gymnasium::{
            Acrobot, AcrobotV1, Action, BRIDGE_SOURCE, CartPole, CartPoleV1, CoreMath,
            DEFAULT_SEED, Dynamics, Gym, IDS, Libm, MountainCar, MountainCarContinuous,
            MountainCarContinuousV0, MountainCarV0, PYTHON_VAR, PlatformLibm, Space, Transition,
            action_index, bridge_argv, python, session, space,
        };
    }

    /// The process protocol (README "Environment protocol"): a program's environment, and
    /// serving a built-in one.
    pub mod process {
        pub use crate::env::process::serve::serve;
        pub use crate::env::process::{Process, ProcessSpec};
    }
}
