//! SVG plots, parsed as XML: the expected elements, and the same bytes on every render.

use std::collections::HashMap;

use crate::cli::friq;
use crate::common::{load, valid_fixture};
use friq::logs::{ReductionLog, TrainingLog};
use friq::plot;
use friq::source::Source;
use quick_xml::Reader;
use quick_xml::events::Event;

/// The series colours (see `src/plot/mod.rs`).
const SCALING: &str = "#1F77B4";
const SET: &str = "#2CA02C";
const TERM: &str = "#969696";
const RULE: &str = "#D62728";
const ACCEPTED: &str = "#2CA02C";
const REJECTED: &str = "#D62728";

/// One SVG element: its name, attributes and text.
#[derive(Debug)]
struct Element {
    name: String,
    attrs: HashMap<String, String>,
    text: String,
}

impl Element {
    fn attr(&self, key: &str) -> &str {
        self.attrs.get(key).map_or("", String::as_str)
    }
}

/// Every element of an SVG document, in order; panics if it is not well-formed XML.
fn elements(svg: &str) -> Vec<Element> {
    let mut reader = Reader::from_str(svg);
    let mut out: Vec<Element> = Vec::new();
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                let attrs = e
                    .attributes()
                    .map(|a| {
                        let a = a.expect("a well-formed attribute");
                        (a.key.as_ref().to_string(), a.value.to_string())
                    })
                    .collect();
                out.push(Element {
                    name: e.name().as_ref().to_string(),
                    attrs,
                    text: String::new(),
                });
            }
            Event::Text(t) => {
                if let Some(last) = out.last_mut() {
                    last.text.push_str(t.as_ref());
                }
            }
            Event::GeneralRef(r) => {
                let c = match r.as_ref() {
                    "apos" => "'",
                    "quot" => "\"",
                    "amp" => "&",
                    "lt" => "<",
                    "gt" => ">",
                    other => panic!("unexpected entity &{other};"),
                };
                if let Some(last) = out.last_mut() {
                    last.text.push_str(c);
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    assert_eq!(out.first().map(|e| e.name.as_str()), Some("svg"));
    for e in &mut out {
        e.text = e.text.trim().to_string();
    }
    out
}

fn count(els: &[Element], name: &str, key: &str, value: &str) -> usize {
    els.iter()
        .filter(|e| e.name == name && e.attr(key) == value)
        .count()
}

#[test]
fn partitions_show_terms_scaling_and_one_marker_per_rule_position() {
    let rb = load(&valid_fixture("table2.frb"));
    assert_eq!(
        plot::file_names(&rb),
        [
            "shift.svg",
            "speed.svg",
            "pole.svg",
            "fall.svg",
            "force.svg"
        ]
    );
    // Distinct rule values per dimension in table2.frb: shift {1}, speed {0, 1},
    // pole {-0.0524, 0, 0.2094}, fall {-1, 1}, force {-1, -0.8, 0.6, 1}.
    for (i, positions) in [1, 2, 3, 2, 4].into_iter().enumerate() {
        let svg = plot::partition(&rb, i).unwrap();
        let els = elements(&svg);
        let dim = rb.dimensions().nth(i).unwrap();
        assert_eq!(
            count(&els, "polyline", "stroke", SCALING),
            1,
            "{}",
            dim.name
        );
        assert_eq!(
            count(&els, "polyline", "stroke", TERM),
            dim.terms.len(),
            "{}",
            dim.name
        );
        assert_eq!(count(&els, "polyline", "stroke", SET), 0, "{}", dim.name);
        assert_eq!(
            count(&els, "circle", "fill", RULE),
            positions,
            "{}",
            dim.name
        );
        for t in &dim.terms {
            assert!(
                els.iter().any(|e| e.name == "text" && e.text == t.name),
                "label {}",
                t.name
            );
        }
        assert_eq!(svg, plot::partition(&rb, i).unwrap(), "same bytes");
    }
    // Rule counts above one are written under the marker: three rules stand upright.
    let pole = elements(&plot::partition(&rb, 2).unwrap());
    assert!(pole.iter().any(|e| e.name == "text" && e.text == "×3"));
}

#[test]
fn fuzzy_sets_are_drawn_and_the_scaling_follows_them() {
    let rb = load(&valid_fixture("fuzzy.frb"));
    let els = elements(&plot::partition(&rb, 0).unwrap());
    assert_eq!(count(&els, "polyline", "stroke", SET), 3);
    let scaling = els
        .iter()
        .find(|e| e.name == "polyline" && e.attr("stroke") == SCALING)
        .unwrap();
    let ys: Vec<&str> = scaling
        .attr("points")
        .split_whitespace()
        .map(|p| p.split(',').nth(1).unwrap())
        .collect();
    let distinct: std::collections::BTreeSet<&str> = ys.iter().copied().collect();
    assert!(
        distinct.len() > 5,
        "a varying scaling function: {distinct:?}"
    );
    // `level` has 4 distinct rule values; two rules do not care about `trend`.
    assert_eq!(count(&els, "circle", "fill", RULE), 4);
    let trend = elements(&plot::partition(&rb, 1).unwrap());
    assert!(
        trend
            .iter()
            .any(|e| e.name == "text" && e.text.contains("2 rules don't care"))
    );
}

const TRAINING: &str = "episode,steps,reward,rules,max_dq,seconds\n\
    1,32,-14310.823782,33,201.5,0.01\n\
    2,51,-13496.629162,42,180,0.02\n\
    3,251,-12918.566569,53,90.25,0.05\n\
    4,1000,5010.575158,55,3,0.25\n";

const REDUCTION: &str = "trial,rules_removed,accepted,steps,reward\n\
    1,0,true,1000,5010.575158\n\
    2,1,false,31,-10042\n\
    3,1,true,1000,5010.575158\n\
    4,2,true,1000,5010.575158\n\
    5,1,false,200,-9000\n";

#[test]
fn the_learning_curve_has_one_line_per_series() {
    let log = TrainingLog::parse(&Source::new("t.csv", TRAINING)).unwrap();
    let svg = plot::learning_curve(&log).unwrap();
    let els = elements(&svg);
    let series: Vec<&Element> = els
        .iter()
        .filter(|e| e.name == "polyline" && e.attr("stroke") == SCALING)
        .collect();
    assert_eq!(series.len(), 3, "reward, steps and rules");
    for s in series {
        assert_eq!(
            s.attr("points").split_whitespace().count(),
            4,
            "one point per episode"
        );
    }
    for desc in ["reward", "steps", "rules"] {
        assert!(
            els.iter().any(|e| e.name == "text" && e.text == desc),
            "{desc}"
        );
    }
    assert_eq!(svg, plot::learning_curve(&log).unwrap());
}

#[test]
fn the_reduction_history_marks_accepted_and_rejected_trials() {
    let log = ReductionLog::parse(&Source::new("r.csv", REDUCTION)).unwrap();
    assert_eq!(log.rules_left(10).unwrap(), [10, 10, 9, 7, 7]);
    let svg = plot::reduction_history(&log, 10).unwrap();
    let els = elements(&svg);
    let lines = els
        .iter()
        .filter(|e| e.name == "polyline" && e.attr("stroke") == SCALING)
        .count();
    assert_eq!(lines, 2, "rules left and reward");
    // One marker per trial in each panel: filled for accepted, rings for rejected.
    assert_eq!(count(&els, "circle", "fill", ACCEPTED), 2 * 3);
    assert_eq!(count(&els, "circle", "stroke", REJECTED), 2 * 2);
    assert!(els.iter().any(|e| {
        e.text
            .contains("from 10 to 7 rules in 5 trials, 3 accepted")
    }));
    assert_eq!(svg, plot::reduction_history(&log, 10).unwrap());
    assert!(
        plot::reduction_history(&log, 2).is_err(),
        "more removed than there were"
    );
}

/// Run `friq` and require exit code 0.
fn succeed(args: &[&str]) {
    let out = friq(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
}

#[test]
fn the_plot_commands_write_svgs_and_report_located_log_errors() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let table2 = "tests/fixtures/valid/table2.frb";
    succeed(&["plot", "partitions", table2, "-o", &path("plots")]);
    for name in ["shift", "speed", "pole", "fall", "force"] {
        elements(&std::fs::read_to_string(path(&format!("plots/{name}.svg"))).unwrap());
    }

    std::fs::write(path("train.csv"), TRAINING).unwrap();
    succeed(&[
        "plot",
        "curve",
        &path("train.csv"),
        "-o",
        &path("curve.svg"),
    ]);
    elements(&std::fs::read_to_string(path("curve.svg")).unwrap());

    std::fs::write(path("red.csv"), REDUCTION).unwrap();
    let (log, out) = (path("red.csv"), path("red.svg"));
    succeed(&[
        "plot",
        "reduction",
        &log,
        "--initial-rules",
        "10",
        "-o",
        &out,
    ]);
    elements(&std::fs::read_to_string(path("red.svg")).unwrap());

    std::fs::write(path("train.csv"), TRAINING.replace("2,51,", "2,5x1,")).unwrap();
    let out = friq(&[
        "plot",
        "curve",
        &path("train.csv"),
        "-o",
        &path("curve.svg"),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!("{}:3:3", path("train.csv")))
            && err.contains("`steps` must be a whole number from 0, got `5x1`"),
        "{err}"
    );
}
