//! The YAML/JSON twin of a rule file: the same content as serde data, losslessly.
//!
//! Numbers are JSON numbers when finite and the strings `"inf"`, `"-inf"`, `"nan"` otherwise
//! (JSON has no infinities). Rule values are term names, numbers, or `"any"`. Every comment
//! the rule file keeps is kept here, under `comments`.
//!
//! Import goes through the language's own checks: the document is turned into a model, printed
//! as `.frb` text and parsed again, so a document is accepted exactly when the equivalent rule
//! file is, and gets the same diagnostics.

use indexmap::IndexMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::error::{Diagnostics, Error, ErrorKind, did_you_mean, list_words};
use crate::language;
use crate::model::{
    Dimension, DimensionComments, EnvironmentDecl, FuzzySet, QualityWord, Rule, RuleBase, Scaling,
    Setting, SettingName, SettingValue, Settings, Start, Term, UniverseSpec,
};
use crate::number;

/// A number that may be infinite or NaN: finite values are plain numbers, others strings.
///
/// ```
/// use friq::exchange::Num;
///
/// assert_eq!(serde_json::to_string(&Num(0.5))?, "0.5");
/// assert_eq!(serde_json::to_string(&Num(f64::INFINITY))?, "\"inf\""); // JSON has no infinity
/// assert_eq!(
///     serde_json::from_str::<Num>("\"-inf\"")?,
///     Num(f64::NEG_INFINITY)
/// );
/// # Ok::<(), serde_json::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl Serialize for Num {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.0.is_finite() {
            s.serialize_f64(self.0)
        } else {
            s.serialize_str(&number::format(self.0))
        }
    }
}

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Num, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            N(f64),
            S(String),
        }
        match Raw::deserialize(d)? {
            Raw::N(v) => Ok(Num(v)),
            Raw::S(s) => number::parse(&s)
                .map(Num)
                .ok_or_else(|| serde::de::Error::custom(format!("expected a number, got `{s}`"))),
        }
    }
}

/// A setting value or a rule value: a number or a word (a term name, `any`, `reference`, ...).
///
/// A document's number is a number and its string a word, so a term named `1e5` or `inf`
/// stays a name; a word that names no term is read as `any` or as a number (`"0.5"`,
/// `"inf"`) where one is wanted.
///
/// ```
/// use friq::exchange::{Num, Value};
///
/// assert_eq!(
///     serde_json::from_str::<Value>("0.3")?,
///     Value::Number(Num(0.3))
/// );
/// assert_eq!(
///     serde_json::from_str::<Value>("\"reference\"")?,
///     Value::Word("reference".into())
/// );
/// # Ok::<(), serde_json::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Value {
    /// A number.
    Number(Num),
    /// A word.
    Word(String),
}

impl<'de> Deserialize<'de> for Value {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Value, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            N(f64),
            S(String),
        }
        Ok(match Raw::deserialize(d)? {
            Raw::N(v) => Value::Number(Num(v)),
            Raw::S(s) => Value::Word(s),
        })
    }
}

/// The whole rule-base.
///
/// ```
/// use friq::exchange::Document;
///
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let mut doc = Document::from_rulebase(&rb);
/// assert_eq!(doc.rulebase, "mountain-car");
/// doc.description = Some("edited as data".into());
/// let edited = doc.into_rulebase("edited.frb")?;
/// assert_eq!(edited.description.as_deref(), Some("edited as data"));
/// assert_eq!(edited.rules, rb.rules);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Document {
    /// The rule-base's name (`rulebase NAME`).
    pub rulebase: String,
    /// The `description` line.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The `environment` the rule-base runs in.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub environment: Option<String>,
    /// Comment lines at the top of the file.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub comments: Vec<String>,
    /// Comment lines above the `description` line.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub description_comments: Vec<String>,
    /// Comment lines above the `environment` line.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub environment_comments: Vec<String>,
    /// The `settings` block, in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub settings: Vec<SettingDoc>,
    /// Comment lines above the `settings` block.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub settings_comments: Vec<String>,
    /// Comment lines after the last setting.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub settings_end_comments: Vec<String>,
    /// The state dimensions, in order.
    pub states: Vec<DimensionDoc>,
    /// The action dimension.
    pub action: DimensionDoc,
    /// The quality words.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub quality: Vec<QualityDoc>,
    /// Comment lines above the `quality` block.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub quality_comments: Vec<String>,
    /// Comment lines after the last quality word.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub quality_end_comments: Vec<String>,
    /// The rules, in order.
    #[serde(default)]
    pub rules: Vec<RuleDoc>,
    /// Comment lines at the end of the file.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub trailing_comments: Vec<String>,
}

/// `name: value`, with comments.
///
/// ```
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let doc = friq::exchange::Document::from_rulebase(&rb);
/// let alpha: &friq::exchange::SettingDoc = &doc.settings[0];
/// assert_eq!(alpha.name, "alpha");
/// assert_eq!(alpha.value, friq::exchange::Value::Number(friq::exchange::Num(0.5)));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettingDoc {
    /// The setting's name (`alpha`).
    pub name: String,
    /// Its value: a number or a word.
    pub value: Value,
    /// Comment lines above it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub comments: Vec<String>,
}

/// A dimension.
///
/// ```
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let doc = friq::exchange::Document::from_rulebase(&rb);
/// let position: &friq::exchange::DimensionDoc = &doc.states[0];
/// assert_eq!(position.name, "position");
/// assert_eq!(position.phrase.as_deref(), Some("the car is {term}"));
/// assert_eq!(position.terms[0].name, "left8");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DimensionDoc {
    /// The dimension's name.
    pub name: String,
    /// Its phrase for sentences (`"the car is {term}"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phrase: Option<String>,
    /// Its label in tables and plots.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// Its unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// Its universe.
    pub universe: UniverseDoc,
    /// A steepness, or the word `terms`.
    pub scaling: Value,
    /// Its grid step (`resolution`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution: Option<Num>,
    /// `start`: one number (fixed) or two (a uniform range).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<Vec<Num>>,
    /// Its terms, in order.
    pub terms: Vec<TermDoc>,
    /// Comment lines above the dimension.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub comments: Vec<String>,
    /// Comment lines above the lines inside its block.
    #[serde(default, skip_serializing_if = "ItemComments::is_empty")]
    pub item_comments: ItemComments,
}

/// Comments above the lines inside a dimension block.
///
/// ```
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let doc = friq::exchange::Document::from_rulebase(&rb);
/// let comments: &friq::exchange::ItemComments = &doc.states[0].item_comments;
/// assert_eq!(comments.universe, ["41 points, δ = 0.1"]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ItemComments {
    /// Above `label`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub label: Vec<String>,
    /// Above `unit`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unit: Vec<String>,
    /// Above `universe`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub universe: Vec<String>,
    /// Above `scaling`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub scaling: Vec<String>,
    /// Above `resolution`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub resolution: Vec<String>,
    /// Above `start`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub start: Vec<String>,
    /// Before the block's closing brace.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub end: Vec<String>,
}

impl ItemComments {
    fn is_empty(&self) -> bool {
        *self == ItemComments::default()
    }
}

/// `{min, max, step}` or `{points: [...]}`.
///
/// ```
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let doc = friq::exchange::Document::from_rulebase(&rb);
/// use friq::exchange::{Num, UniverseDoc};
/// let UniverseDoc::Range { min, max, .. } = &doc.states[0].universe else {
///     panic!("a range");
/// };
/// assert_eq!((min, max), (&Num(-2.0), &Num(2.0)));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum UniverseDoc {
    /// `universe MIN .. MAX step STEP`.
    Range {
        /// The lowest point.
        min: Num,
        /// The highest point.
        max: Num,
        /// The step between points.
        step: Num,
    },
    /// `universe points P1, P2, ...`.
    Points {
        /// The points, ascending.
        points: Vec<Num>,
    },
}

/// A term.
///
/// ```
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let doc = friq::exchange::Document::from_rulebase(&rb);
/// let term: &friq::exchange::TermDoc = &doc.states[0].terms[0];
/// assert_eq!((term.name.as_str(), term.value.0), ("left8", -1.5));
/// assert_eq!(term.label.as_deref(), Some("far left"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TermDoc {
    /// The term's name.
    pub name: String,
    /// Its value (the term's point).
    pub value: Num,
    /// Its triangular fuzzy set, when given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub triangle: Option<[Num; 3]>,
    /// Its trapezoidal fuzzy set, when given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trapezoid: Option<[Num; 4]>,
    /// Its label in tables and sentences.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// Its phrase for sentences.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phrase: Option<String>,
    /// Comment lines above it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub comments: Vec<String>,
}

/// A quality word.
///
/// ```
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let doc = friq::exchange::Document::from_rulebase(&rb);
/// let word: &friq::exchange::QualityDoc = &doc.quality[0];
/// assert!(word.low.0 <= word.high.0, "{word:?}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QualityDoc {
    /// The quality word.
    pub word: String,
    /// The lowest q it names.
    pub low: Num,
    /// The highest q it names.
    pub high: Num,
    /// The q a rule given only the word takes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub typical: Option<Num>,
    /// Comment lines above it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub comments: Vec<String>,
}

/// A rule: `if` maps state dimensions to values (left out = any), `then` is the action.
///
/// ```
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let doc = friq::exchange::Document::from_rulebase(&rb);
/// let rule: &friq::exchange::RuleDoc = &doc.rules[0];
/// assert_eq!(rule.conditions.len(), 2); // position and velocity
/// assert_eq!(rule.q.0, rb.rules[0].q);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RuleDoc {
    /// Each named state dimension's value (a term name or a number); a dimension left out is `any`.
    #[serde(rename = "if")]
    pub conditions: IndexMap<String, Value>,
    /// The action (a term name or a number).
    pub then: Value,
    /// The quality word, when given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quality: Option<String>,
    /// The rule's q.
    pub q: Num,
    /// Comment lines above it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub comments: Vec<String>,
}

impl Document {
    /// The document of a rule-base.
    pub fn from_rulebase(rb: &RuleBase) -> Document {
        Document {
            rulebase: rb.name.clone(),
            description: rb.description.clone(),
            environment: rb.environment.as_ref().map(ToString::to_string),
            comments: rb.comments.clone(),
            description_comments: rb.description_comments.clone(),
            environment_comments: rb.environment_comments.clone(),
            settings: rb
                .settings
                .entries
                .iter()
                .map(|s| SettingDoc {
                    name: s.name.as_str().into(),
                    value: setting_doc(&s.value),
                    comments: s.comments.clone(),
                })
                .collect(),
            settings_comments: rb.settings.comments.clone(),
            settings_end_comments: rb.settings.end_comments.clone(),
            states: rb.states.iter().map(dimension_doc).collect(),
            action: dimension_doc(&rb.action),
            quality: rb
                .quality
                .iter()
                .map(|w| QualityDoc {
                    word: w.word.clone(),
                    low: Num(w.low),
                    high: Num(w.high),
                    typical: w.typical.map(Num),
                    comments: w.comments.clone(),
                })
                .collect(),
            quality_comments: rb.quality_comments.clone(),
            quality_end_comments: rb.quality_end_comments.clone(),
            rules: rb.rules.iter().map(|r| rule_doc(rb, r)).collect(),
            trailing_comments: rb.trailing_comments.clone(),
        }
    }

    /// The rule-base of a document, checked exactly as the equivalent rule file would be.
    /// `name` is the document's file name, for messages.
    pub fn into_rulebase(self, name: &str) -> Result<RuleBase, Diagnostics> {
        let rb = self.to_model(name)?;
        let text = language::print(&rb);
        crate::check::parse_str(&format!("{name} (as .frb)"), &text)
    }

    fn to_model(&self, name: &str) -> Result<RuleBase, Diagnostics> {
        let mut errors = Vec::new();
        let mut entries = Vec::new();
        for s in &self.settings {
            match SettingName::parse(&s.name) {
                Some(n) => entries.push(Setting {
                    name: n,
                    value: setting_value(&s.value),
                    comments: s.comments.clone(),
                }),
                None => errors.push(unknown(name, "setting", &s.name, SettingName::names())),
            }
        }
        entries.sort_by_key(|s| s.name);
        let states: Vec<Dimension> = self
            .states
            .iter()
            .map(|d| dimension(name, d, &mut errors))
            .collect();
        let action = dimension(name, &self.action, &mut errors);
        let quality: Vec<QualityWord> = self
            .quality
            .iter()
            .map(|w| QualityWord {
                word: w.word.clone(),
                low: w.low.0,
                high: w.high.0,
                typical: w.typical.map(|t| t.0),
                comments: w.comments.clone(),
            })
            .collect();
        let mut rules = Vec::new();
        for (i, r) in self.rules.iter().enumerate() {
            if let Some(e) = quality_error(name, i, r, &quality) {
                errors.push(e);
            }
            if let Some(rule) = rule(name, i, r, &states, &action, &mut errors) {
                rules.push(rule);
            }
        }
        let environment = self.environment.as_deref().map(|text| {
            EnvironmentDecl::parse(text).unwrap_or_else(|| {
                errors.push(
                    Error::new(
                        ErrorKind::InvalidValue,
                        format!("{name}: `environment` `{text}` is not a built-in name, `process \"COMMAND\"` or `gymnasium \"ID\"`"),
                    )
                    .hint("write it as in a rule file, e.g. `cartpole` or `process \"python3 env.py\"`"),
                );
                EnvironmentDecl::Builtin(text.to_owned())
            })
        });
        if !errors.is_empty() {
            return Err(Diagnostics(errors));
        }
        Ok(RuleBase {
            name: self.rulebase.clone(),
            description: self.description.clone(),
            environment,
            comments: self.comments.clone(),
            description_comments: self.description_comments.clone(),
            environment_comments: self.environment_comments.clone(),
            settings: Settings {
                entries,
                comments: self.settings_comments.clone(),
                end_comments: self.settings_end_comments.clone(),
            },
            states,
            action,
            quality,
            quality_comments: self.quality_comments.clone(),
            quality_end_comments: self.quality_end_comments.clone(),
            rules,
            trailing_comments: self.trailing_comments.clone(),
        })
    }
}

fn setting_doc(v: &SettingValue) -> Value {
    match v {
        SettingValue::Number(n) => Value::Number(Num(*n)),
        SettingValue::Word(w) => Value::Word(w.clone()),
    }
}

fn setting_value(v: &Value) -> SettingValue {
    match v {
        Value::Number(n) => SettingValue::Number(n.0),
        Value::Word(w) => {
            number::parse(w).map_or_else(|| SettingValue::Word(w.clone()), SettingValue::Number)
        }
    }
}

fn dimension_doc(d: &Dimension) -> DimensionDoc {
    let c = &d.item_comments;
    DimensionDoc {
        name: d.name.clone(),
        phrase: d.phrase.clone(),
        label: d.label.clone(),
        unit: d.unit.clone(),
        universe: match &d.universe {
            UniverseSpec::Range { min, max, step } => UniverseDoc::Range {
                min: Num(*min),
                max: Num(*max),
                step: Num(*step),
            },
            UniverseSpec::Points(p) => UniverseDoc::Points {
                points: p.iter().map(|v| Num(*v)).collect(),
            },
        },
        scaling: match d.scaling {
            Scaling::Constant(s) => Value::Number(Num(s)),
            Scaling::Terms => Value::Word("terms".into()),
        },
        resolution: d.resolution.map(Num),
        start: d.start.map(|s| match s {
            Start::Fixed(v) => vec![Num(v)],
            Start::Uniform { low, high } => vec![Num(low), Num(high)],
        }),
        terms: d
            .terms
            .iter()
            .map(|t| TermDoc {
                name: t.name.clone(),
                value: Num(t.value),
                triangle: match t.set {
                    Some(FuzzySet::Triangle(p)) => Some(p.map(Num)),
                    _ => None,
                },
                trapezoid: match t.set {
                    Some(FuzzySet::Trapezoid(p)) => Some(p.map(Num)),
                    _ => None,
                },
                label: t.label.clone(),
                phrase: t.phrase.clone(),
                comments: t.comments.clone(),
            })
            .collect(),
        comments: d.comments.clone(),
        item_comments: ItemComments {
            label: c.label.clone(),
            unit: c.unit.clone(),
            universe: c.universe.clone(),
            scaling: c.scaling.clone(),
            resolution: c.resolution.clone(),
            start: c.start.clone(),
            end: c.end.clone(),
        },
    }
}

fn dimension(file: &str, d: &DimensionDoc, errors: &mut Vec<Error>) -> Dimension {
    let scaling = match &d.scaling {
        Value::Number(n) => Scaling::Constant(n.0),
        Value::Word(w) if w == "terms" => Scaling::Terms,
        Value::Word(w) => {
            errors.push(Error::new(
                ErrorKind::InvalidValue,
                format!(
                    "{file}: `scaling` of `{}` must be a number or `terms`, got `{w}`",
                    d.name
                ),
            ));
            Scaling::Constant(1.0)
        }
    };
    let c = &d.item_comments;
    Dimension {
        name: d.name.clone(),
        phrase: d.phrase.clone(),
        label: d.label.clone(),
        unit: d.unit.clone(),
        universe: match &d.universe {
            UniverseDoc::Range { min, max, step } => UniverseSpec::Range {
                min: min.0,
                max: max.0,
                step: step.0,
            },
            UniverseDoc::Points { points } => {
                UniverseSpec::Points(points.iter().map(|p| p.0).collect())
            }
        },
        scaling,
        resolution: d.resolution.map(|r| r.0),
        start: match d.start.as_deref() {
            None => None,
            Some([v]) => Some(Start::Fixed(v.0)),
            Some([low, high]) => Some(Start::Uniform {
                low: low.0,
                high: high.0,
            }),
            Some(other) => {
                errors.push(Error::new(
                    ErrorKind::InvalidValue,
                    format!(
                        "{file}: `start` of `{}` must be one number or two, got {}",
                        d.name,
                        other.len()
                    ),
                ));
                None
            }
        },
        terms: d
            .terms
            .iter()
            .map(|t| Term {
                name: t.name.clone(),
                value: t.value.0,
                set: match (&t.triangle, &t.trapezoid) {
                    (Some(p), _) => Some(FuzzySet::Triangle(p.map(|n| n.0))),
                    (None, Some(p)) => Some(FuzzySet::Trapezoid(p.map(|n| n.0))),
                    (None, None) => None,
                },
                label: t.label.clone(),
                phrase: t.phrase.clone(),
                comments: t.comments.clone(),
            })
            .collect(),
        comments: d.comments.clone(),
        item_comments: DimensionComments {
            label: c.label.clone(),
            unit: c.unit.clone(),
            universe: c.universe.clone(),
            scaling: c.scaling.clone(),
            resolution: c.resolution.clone(),
            start: c.start.clone(),
            end: c.end.clone(),
        },
    }
}

fn rule_doc(rb: &RuleBase, r: &Rule) -> RuleDoc {
    let conditions = rb
        .states
        .iter()
        .zip(&r.states)
        .filter(|(_, v)| !v.is_nan())
        .map(|(d, v)| (d.name.clone(), value_doc(d, *v)))
        .collect();
    RuleDoc {
        conditions,
        then: value_doc(&rb.action, r.action),
        quality: rb.quality_word(r.q).map(str::to_string),
        q: Num(r.q),
        comments: r.comments.clone(),
    }
}

fn value_doc(d: &Dimension, v: f64) -> Value {
    match d.term_at(v) {
        Some(t) => Value::Word(t.name.clone()),
        None => Value::Number(Num(v)),
    }
}

fn rule(
    file: &str,
    i: usize,
    r: &RuleDoc,
    states: &[Dimension],
    action: &Dimension,
    errors: &mut Vec<Error>,
) -> Option<Rule> {
    let mut values = vec![f64::NAN; states.len()];
    let mut ok = true;
    for (dim_name, v) in &r.conditions {
        match states.iter().position(|d| &d.name == dim_name) {
            Some(k) => match resolve(file, i, &states[k], v) {
                Ok(x) => values[k] = x,
                Err(e) => {
                    errors.push(e);
                    ok = false;
                }
            },
            None => {
                errors.push(unknown(
                    file,
                    &format!("dimension in rule {}", i + 1),
                    dim_name,
                    states.iter().map(|d| d.name.as_str()),
                ));
                ok = false;
            }
        }
    }
    let action_value = resolve(file, i, action, &r.then)
        .map_err(|e| errors.push(e))
        .ok();
    (ok && action_value.is_some()).then(|| Rule {
        states: values,
        action: action_value.unwrap_or(f64::NAN),
        q: r.q.0,
        comments: r.comments.clone(),
    })
}

/// A rule's `quality` must be a word of the document and agree with its `q`, as in a rule
/// file (the `.frb` parser's check; the printed twin carries no word to check).
fn quality_error(file: &str, i: usize, r: &RuleDoc, quality: &[QualityWord]) -> Option<Error> {
    let word = r.quality.as_deref()?;
    if !quality.iter().any(|w| w.word == word) {
        let what = format!("quality word in rule {}", i + 1);
        return Some(unknown(
            file,
            &what,
            word,
            quality.iter().map(|w| w.word.as_str()),
        ));
    }
    let actual = crate::model::word_for(quality, r.q.0).map(|w| w.word.as_str());
    (actual != Some(word)).then(|| {
        let is = actual.map_or("no quality word".to_string(), |a| format!("`{a}`"));
        Error::new(
            ErrorKind::InvalidValue,
            format!(
                "{file}: rule {}: q = {} is {is}, not `{word}`",
                i + 1,
                crate::number::format(r.q.0)
            ),
        )
        .hint("change the word or the q, or leave one of them out")
    })
}

fn resolve(file: &str, i: usize, d: &Dimension, v: &Value) -> Result<f64, Error> {
    match v {
        Value::Number(n) => Ok(n.0),
        Value::Word(w) => match d.term_named(w) {
            Some(t) => Ok(t.value),
            None if w == "any" => Ok(f64::NAN),
            None => number::parse(w).ok_or_else(|| {
                unknown(
                    file,
                    &format!("term of `{}` in rule {}", d.name, i + 1),
                    w,
                    d.terms.iter().map(|t| t.name.as_str()),
                )
            }),
        },
    }
}

fn unknown<'a>(
    file: &str,
    what: &str,
    name: &str,
    candidates: impl Iterator<Item = &'a str> + Clone,
) -> Error {
    let all: Vec<&str> = candidates.clone().collect();
    let e = Error::new(
        ErrorKind::UnknownName,
        format!("{file}: unknown {what} `{name}`"),
    );
    match did_you_mean(name, candidates) {
        Some(s) => e.hint(format!("did you mean `{s}`?")),
        None => e.hint(format!("known: {}", list_words(&all))),
    }
}
