//! Reading the fields of one reply, each problem named by its field.

use serde_json::{Map, Value};

use super::error::ReplyProblem;

/// A reply line as a JSON object; an `{"error": "..."}` reply is the environment's refusal.
///
/// # Errors
/// The line is not one JSON object, or it is an error reply.
pub fn parse(line: &str) -> Result<Map<String, Value>, ReplyProblem> {
    match serde_json::from_str::<Value>(line) {
        Ok(Value::Object(map)) => match map.get("error") {
            None | Some(Value::Null) => Ok(map),
            Some(Value::String(e)) => Err(ReplyProblem::Refused(e.clone())),
            Some(other) => Err(ReplyProblem::Refused(other.to_string())),
        },
        Ok(_) => Err(ReplyProblem::NotObject),
        // Python's `json.dumps` writes these for non-finite floats; say so rather than "expected
        // value at column 9".
        Err(_) if ["NaN", "Infinity"].iter().any(|t| line.contains(t)) => {
            Err(ReplyProblem::NonFinite)
        }
        Err(e) => Err(ReplyProblem::NotJson(e.to_string())),
    }
}

/// `field` must be `expected`.
pub fn invalid(field: impl Into<String>, expected: impl Into<String>) -> ReplyProblem {
    ReplyProblem::Invalid {
        field: field.into(),
        expected: expected.into(),
    }
}

/// The object under `key`.
pub fn object<'a>(
    reply: &'a Map<String, Value>,
    key: &'static str,
) -> Result<&'a Map<String, Value>, ReplyProblem> {
    match reply.get(key) {
        None => Err(ReplyProblem::Missing(key)),
        Some(Value::Object(m)) => Ok(m),
        Some(_) => Err(invalid(key, "an object")),
    }
}

/// A finite number; `field` names it in the error (built only on error).
pub fn number(v: &Value, field: impl FnOnce() -> String) -> Result<f64, ReplyProblem> {
    v.as_f64()
        .filter(|x| x.is_finite())
        .ok_or_else(|| invalid(field(), "a number"))
}

/// The finite number under `key`.
pub fn required_number(reply: &Map<String, Value>, key: &'static str) -> Result<f64, ReplyProblem> {
    number(reply.get(key).ok_or(ReplyProblem::Missing(key))?, || {
        key.to_owned()
    })
}

/// The boolean under `key`: JSON `true` or `false`, not 0 or 1.
pub fn flag(reply: &Map<String, Value>, key: &'static str) -> Result<bool, ReplyProblem> {
    match reply.get(key) {
        None => Err(ReplyProblem::Missing(key)),
        Some(Value::Bool(b)) => Ok(*b),
        Some(other) => Err(invalid(key, format!("`true` or `false`, not `{other}`"))),
    }
}

/// Writes the list of numbers under `key` into `out`, replacing it.
pub fn numbers(
    reply: &Map<String, Value>,
    key: &'static str,
    out: &mut Vec<f64>,
) -> Result<(), ReplyProblem> {
    let list = match reply.get(key) {
        None => return Err(ReplyProblem::Missing(key)),
        Some(Value::Array(a)) => a,
        Some(_) => return Err(invalid(key, "a list of numbers")),
    };
    out.clear();
    for (i, v) in list.iter().enumerate() {
        out.push(number(v, || format!("{key}[{i}]"))?);
    }
    Ok(())
}

/// Writes `obs` into `obs`, which has the spec's length.
pub fn observation(reply: &Map<String, Value>, obs: &mut [f64]) -> Result<(), ReplyProblem> {
    let list = match reply.get("obs") {
        None => return Err(ReplyProblem::Missing("obs")),
        Some(Value::Array(a)) => a,
        Some(_) => return Err(invalid("obs", "a list of numbers")),
    };
    if list.len() != obs.len() {
        return Err(ReplyProblem::ObsLength {
            expected: obs.len(),
            found: list.len(),
        });
    }
    for (i, (o, v)) in obs.iter_mut().zip(list).enumerate() {
        *o = number(v, || format!("obs[{i}]"))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_checked_by_name() {
        let m = parse(r#"{"obs":[1,2.5],"reward":-1,"terminated":1,"state":[0,null]}"#).unwrap();
        let mut obs = [0.0; 2];
        observation(&m, &mut obs).unwrap();
        assert_eq!(obs, [1.0, 2.5]);
        let mut short = [0.0; 3];
        assert_eq!(
            observation(&m, &mut short).unwrap_err().to_string(),
            "`obs` has 2 values, the environment's spec says 3"
        );
        assert_eq!(required_number(&m, "reward"), Ok(-1.0));
        assert_eq!(
            flag(&m, "terminated").unwrap_err().to_string(),
            "`terminated` must be `true` or `false`, not `1`"
        );
        assert_eq!(
            flag(&m, "truncated"),
            Err(ReplyProblem::Missing("truncated"))
        );
        let mut state = Vec::new();
        assert_eq!(
            numbers(&m, "state", &mut state).unwrap_err().to_string(),
            "`state[1]` must be a number"
        );
    }

    #[test]
    fn lines_that_are_not_objects() {
        assert_eq!(parse("[1]"), Err(ReplyProblem::NotObject));
        assert_eq!(parse(r#"{"obs":[NaN]}"#), Err(ReplyProblem::NonFinite));
        assert_eq!(
            parse(r#"{"obs":[-Infinity]}"#),
            Err(ReplyProblem::NonFinite)
        );
        assert!(matches!(parse("hello"), Err(ReplyProblem::NotJson(_))));
        assert_eq!(
            parse(r#"{"error":"no such op"}"#),
            Err(ReplyProblem::Refused("no such op".into()))
        );
        assert!(parse(r#"{"error":null,"obs":[]}"#).is_ok());
    }
}
