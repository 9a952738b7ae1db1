//! The `spec` reply: what a process environment observes and which actions it takes, and
//! its check against a rule-base.

use std::fmt;

use serde_json::{Map, Value, json};

use super::error::{ProcessError, ReplyProblem};
use super::reply;
use crate::number::format as num;

/// The most observation values a spec may announce (far above any usable rule-base).
const MAX_DIMS: u64 = 1 << 16;

/// An action term matches an allowed value this close (relative to the larger magnitude, at
/// least 1): rule files write `-0.4` where a generated grid holds `-0.3999999999999999`.
const ACTION_TOLERANCE: f64 = 1e-9;

/// What a process environment announced in its `spec` reply.
#[derive(Debug, Clone, PartialEq)]
pub struct ProcessSpec {
    /// The number of observation values.
    pub dims: usize,
    /// The observation values' names, when given (as many as `dims`).
    pub names: Option<Vec<String>>,
    /// The action values it takes.
    pub actions: Actions,
    /// The success threshold on the mean reward per episode (`reward_threshold`, as
    /// Gymnasium's `env.spec.reward_threshold`), when the environment sends one.
    pub reward_threshold: Option<f64>,
}

/// The action values an environment takes.
///
/// ```
/// use friq::env::Actions;
///
/// assert_eq!(Actions::Values(vec![0.0, 1.0]).to_string(), "one of 0, 1");
/// let range = Actions::Range {
///     low: -1.0,
///     high: 1.0,
/// };
/// assert_eq!(range.to_string(), "any value from -1 to 1");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum Actions {
    /// Exactly these values (a discrete action).
    Values(Vec<f64>),
    /// Any value from `low` to `high` (a continuous action).
    Range {
        /// The smallest value.
        low: f64,
        /// The largest value.
        high: f64,
    },
}

impl fmt::Display for Actions {
    /// `one of 0, 1` or `any value from -1 to 1`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Actions::Values(v) => {
                let v: Vec<String> = v.iter().map(|&x| num(x)).collect();
                write!(f, "one of {}", v.join(", "))
            }
            Actions::Range { low, high } => {
                write!(f, "any value from {} to {}", num(*low), num(*high))
            }
        }
    }
}

impl Actions {
    /// The value the environment takes for the action term `value`: the matching allowed
    /// value (within 1e-9 relative, at least 1e-9), or `value` itself in a range. O(allowed
    /// values).
    pub fn resolve(&self, value: f64) -> Option<f64> {
        match self {
            Actions::Values(allowed) => allowed.iter().copied().find(|&a| {
                (a - value).abs() <= ACTION_TOLERANCE * a.abs().max(value.abs()).max(1.0)
            }),
            Actions::Range { low, high } => (*low..=*high).contains(&value).then_some(value),
        }
    }
}

impl ProcessSpec {
    /// Reads a `spec` reply.
    ///
    /// # Errors
    /// The first field that is missing or not what the protocol asks for.
    pub fn from_reply(reply: &Map<String, Value>) -> Result<ProcessSpec, ReplyProblem> {
        let observation = reply::object(reply, "observation")?;
        let dims = match observation.get("dims") {
            None => return Err(ReplyProblem::Missing("observation.dims")),
            Some(d) => d
                .as_u64()
                .filter(|d| (1..=MAX_DIMS).contains(d))
                .ok_or_else(|| {
                    reply::invalid(
                        "observation.dims",
                        format!("a whole number from 1 to {MAX_DIMS}"),
                    )
                })? as usize,
        };
        let names = match observation.get("names") {
            None | Some(Value::Null) => None,
            Some(Value::Array(a))
                if a.len() == dims
                    && a.iter().all(|n| n.as_str().is_some_and(|s| !s.is_empty())) =>
            {
                Some(
                    a.iter()
                        .filter_map(|n| n.as_str().map(String::from))
                        .collect(),
                )
            }
            Some(_) => {
                return Err(reply::invalid(
                    "observation.names",
                    format!("a list of {dims} non-empty strings, one per observed value"),
                ));
            }
        };
        let actions = Self::actions(reply::object(reply, "action")?)?;
        let reward_threshold =
            match reply.get("reward_threshold") {
                None | Some(Value::Null) => None,
                Some(v) => Some(v.as_f64().filter(|t| t.is_finite()).ok_or_else(|| {
                    reply::invalid("reward_threshold", "a finite number or null")
                })?),
            };
        Ok(ProcessSpec {
            dims,
            names,
            actions,
            reward_threshold,
        })
    }

    fn actions(action: &Map<String, Value>) -> Result<Actions, ReplyProblem> {
        if let Some(values) = action.get("values") {
            let list = values
                .as_array()
                .filter(|v| !v.is_empty())
                .ok_or_else(|| reply::invalid("action.values", "a non-empty list of numbers"))?;
            let values = list
                .iter()
                .enumerate()
                .map(|(i, v)| reply::number(v, || format!("action.values[{i}]")))
                .collect::<Result<Vec<f64>, _>>()?;
            return Ok(Actions::Values(values));
        }
        match (action.get("low"), action.get("high")) {
            (Some(low), Some(high)) => {
                let low = reply::number(low, || "action.low".to_owned())?;
                let high = reply::number(high, || "action.high".to_owned())?;
                if low > high {
                    return Err(reply::invalid("action.low", "at most `action.high`"));
                }
                Ok(Actions::Range { low, high })
            }
            _ => Err(ReplyProblem::Missing("action.values")),
        }
    }

    /// The spec as the protocol's reply (what `friq env serve` answers to `spec`).
    pub fn to_reply(&self) -> Value {
        let mut observation = json!({ "dims": self.dims });
        if let Some(names) = &self.names {
            observation["names"] = json!(names);
        }
        let action = match &self.actions {
            Actions::Values(v) => json!({ "values": v }),
            Actions::Range { low, high } => json!({ "low": low, "high": high }),
        };
        let mut reply = json!({ "observation": observation, "action": action });
        if let Some(t) = self.reward_threshold {
            reply["reward_threshold"] = json!(t);
        }
        reply
    }

    /// Checks the spec against a rule-base with `state_dims` state dimensions and the action
    /// term values `actions`; `command` names the environment in the error.
    ///
    /// # Errors
    /// [`ProcessError::Dimensions`] or, for the first action term the environment does not
    /// take, [`ProcessError::Action`] (its `index` locates the term).
    pub fn check_fit(
        &self,
        command: &str,
        state_dims: usize,
        actions: &[f64],
    ) -> Result<(), ProcessError> {
        if state_dims != self.dims {
            return Err(ProcessError::Dimensions {
                command: command.to_owned(),
                observed: self.dims,
                names: self.names.clone(),
                found: state_dims,
            });
        }
        match actions
            .iter()
            .position(|&a| self.actions.resolve(a).is_none())
        {
            Some(index) => Err(ProcessError::Action {
                command: command.to_owned(),
                index,
                value: actions[index],
                allowed: self.actions.clone(),
            }),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> Result<ProcessSpec, ReplyProblem> {
        match serde_json::from_str::<Value>(text).unwrap() {
            Value::Object(m) => ProcessSpec::from_reply(&m),
            _ => unreachable!("tests give objects"),
        }
    }

    #[test]
    fn reads_both_kinds_of_action_and_round_trips() {
        let s =
            spec(r#"{"observation":{"dims":2,"names":["x","v"]},"action":{"values":[-1,0,1]}}"#)
                .unwrap();
        assert_eq!(s.dims, 2);
        assert_eq!(
            s.names.as_deref(),
            Some(&["x".to_owned(), "v".to_owned()][..])
        );
        assert_eq!(s.actions, Actions::Values(vec![-1.0, 0.0, 1.0]));
        let r = spec(r#"{"observation":{"dims":1},"action":{"low":-2,"high":2.5}}"#).unwrap();
        assert_eq!(
            r.actions,
            Actions::Range {
                low: -2.0,
                high: 2.5
            }
        );
        assert_eq!(r.names, None);
        assert_eq!((s.reward_threshold, r.reward_threshold), (None, None));
        let t =
            spec(r#"{"observation":{"dims":1},"action":{"values":[0,1]},"reward_threshold":-110}"#)
                .unwrap();
        assert_eq!(t.reward_threshold, Some(-110.0));
        for s in [s, r, t] {
            let Value::Object(m) = s.to_reply() else {
                unreachable!()
            };
            assert_eq!(ProcessSpec::from_reply(&m).unwrap(), s);
        }
    }

    #[test]
    fn a_bad_spec_names_the_field() {
        let err = |t: &str| spec(t).unwrap_err().to_string();
        assert_eq!(
            err(r#"{"action":{"values":[1]}}"#),
            "the field `observation` is missing"
        );
        assert_eq!(
            err(r#"{"observation":{"dims":0},"action":{"values":[1]}}"#),
            "`observation.dims` must be a whole number from 1 to 65536"
        );
        assert_eq!(
            err(r#"{"observation":{"dims":2,"names":["x"]},"action":{"values":[1]}}"#),
            "`observation.names` must be a list of 2 non-empty strings, one per observed value"
        );
        assert_eq!(
            err(r#"{"observation":{"dims":1},"action":{}}"#),
            "the field `action.values` is missing"
        );
        assert_eq!(
            err(r#"{"observation":{"dims":1},"action":{"values":[1,"2"]}}"#),
            "`action.values[1]` must be a number"
        );
        assert_eq!(
            err(r#"{"observation":{"dims":1},"action":{"low":1,"high":0}}"#),
            "`action.low` must be at most `action.high`"
        );
        assert_eq!(
            err(r#"{"observation":{"dims":1},"action":{"values":[1]},"reward_threshold":"high"}"#),
            "`reward_threshold` must be a finite number or null"
        );
    }

    #[test]
    fn check_fit_names_the_mismatch() {
        let s = ProcessSpec {
            dims: 2,
            names: Some(vec!["x".into(), "v".into()]),
            actions: Actions::Values(vec![-0.4, 0.0, 1.0]),
            reward_threshold: None,
        };
        assert_eq!(
            s.check_fit("env", 2, &[-0.3999999999999999, 0.0, 1.0]),
            Ok(())
        );
        assert_eq!(
            s.check_fit("env", 3, &[0.0]).unwrap_err().to_string(),
            "the environment process `env` observes 2 values (`x`, `v`), the rule-base has 3 state dimensions"
        );
        let err = s.check_fit("env", 2, &[0.0, 0.5]).unwrap_err();
        assert!(matches!(err, ProcessError::Action { index: 1, .. }));
        assert_eq!(
            err.to_string(),
            "the environment process `env` does not take the action value 0.5 (action term 1, 0-based); it takes one of -0.4, 0, 1"
        );
        let range = ProcessSpec {
            actions: Actions::Range {
                low: -1.0,
                high: 1.0,
            },
            ..s
        };
        assert!(range.check_fit("env", 2, &[-1.0, 1.0]).is_ok());
        assert!(
            range
                .check_fit("env", 2, &[1.5])
                .unwrap_err()
                .to_string()
                .ends_with("it takes any value from -1 to 1")
        );
        assert_eq!(range.actions.resolve(f64::NAN), None);
    }
}
