//! SVG plots, parsed as XML: the expected elements, and the same bytes on every render.

use std::collections::HashMap;

use crate::cli::friq;
use crate::common::{load, valid_fixture};
use friq::Source;
use friq::logs::{ReductionLog, TrainingLog};
use friq::plot;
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

const REDUCTION: &str = "trial,rules_removed,accepted,steps,reward,rules\n\
    1,0,true,1000,5010.575158,10\n\
    2,1,false,31,-10042,10\n\
    3,1,true,1000,5010.575158,9\n\
    4,2,true,1000,5010.575158,7\n\
    5,1,false,200,-9000,7\n\
    6,7,false,none,none,7\n";

#[test]
fn the_learning_curve_has_one_line_per_series() {
    let log = TrainingLog::parse(&Source::new("t.csv", TRAINING)).unwrap();
    let svg = plot::learning_curve(&log, &plot::CurveMarks::default()).unwrap();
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
    assert_eq!(
        svg,
        plot::learning_curve(&log, &plot::CurveMarks::default()).unwrap()
    );
}

#[test]
fn the_learning_curve_marks_the_success_threshold_and_the_stop_episode() {
    let log = TrainingLog::parse(&Source::new("t.csv", TRAINING)).unwrap();
    let marks = plot::CurveMarks {
        success_above: Some(0.0),
        stop_episode: Some(4),
    };
    let els = elements(&plot::learning_curve(&log, &marks).unwrap());
    let lines = |colour: &str| -> Vec<&Element> {
        els.iter()
            .filter(|e| e.name == "polyline" && e.attr("stroke") == colour)
            .collect()
    };
    // One level line on the reward panel, one vertical line per panel.
    assert_eq!(lines("#2CA02C").len(), 1, "the threshold");
    let stops = lines("#FF7F0E");
    assert_eq!(stops.len(), 3, "the stop episode on every panel");
    for s in stops {
        let xs: Vec<&str> = s
            .attr("points")
            .split_whitespace()
            .map(|p| p.split(',').next().unwrap())
            .collect();
        assert!(xs.len() == 2 && xs[0] == xs[1], "vertical: {xs:?}");
    }
    for label in ["success: reward above 0", "stop test held after episode 4"] {
        assert!(els.iter().any(|e| e.text == label), "{label}");
    }
}

#[test]
fn the_reduction_history_marks_accepted_and_rejected_trials() {
    let log = ReductionLog::parse(&Source::new("r.csv", REDUCTION)).unwrap();
    assert_eq!(log.rules_left(), [10, 10, 9, 7, 7, 7]);
    let svg = plot::reduction_history(&log).unwrap();
    let els = elements(&svg);
    let lines = els
        .iter()
        .filter(|e| e.name == "polyline" && e.attr("stroke") == SCALING)
        .count();
    assert_eq!(lines, 2, "rules left and reward");
    // The reward line follows the current rule-base: the input (trial 1), then trials 3 and 4.
    let reward_line = els
        .iter()
        .filter(|e| e.name == "polyline" && e.attr("stroke") == SCALING)
        .nth(1)
        .unwrap();
    assert_eq!(reward_line.attr("points").split_whitespace().count(), 3);
    // One marker per trial in each panel: filled for accepted, rings for rejected; the
    // trial that ran no episode (an empty candidate) has no reward point.
    assert_eq!(count(&els, "circle", "fill", ACCEPTED), 2 * 3);
    assert_eq!(count(&els, "circle", "stroke", REJECTED), 3 + 2);
    assert!(els.iter().any(|e| {
        e.text
            .contains("from 10 to 7 rules in 6 trials, 2 accepted, 3 rejected")
    }));
    assert_eq!(svg, plot::reduction_history(&log).unwrap());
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
    // The log records where the reduction started; `--initial-rules` is only checked.
    succeed(&["plot", "reduction", &log, "-o", &out]);
    elements(&std::fs::read_to_string(path("red.svg")).unwrap());
    succeed(&[
        "plot",
        "reduction",
        &log,
        "--initial-rules",
        "10",
        "-o",
        &out,
    ]);
    let o = friq(&[
        "plot",
        "reduction",
        &log,
        "--initial-rules",
        "18446744073709551615",
        "-o",
        &out,
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("the reduction started from 10 rules") && !err.contains("-1 rules"),
        "{err}"
    );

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

/// A surface's cells and legend, read back from its SVG.
struct SurfaceSvg {
    /// The cells' fill colours, row by row from the bottom, left to right.
    cells: Vec<String>,
    /// The legend: swatch colour and text per entry.
    legend: Vec<(String, String)>,
}

/// Read a surface SVG of `n`×`n` cells: the cells are the `n * n` largest coloured rectangles
/// (legend swatches are 14×10 and followed by their text, colour bar steps are thin).
fn surface_svg(svg: &str, n: usize) -> SurfaceSvg {
    let els = elements(svg);
    let px = |e: &Element, k: &str| e.attr(k).parse::<i32>().unwrap();
    let mut legend = Vec::new();
    let mut cells: Vec<(i32, i32, String)> = Vec::new();
    for (i, e) in els.iter().enumerate() {
        if e.name != "rect" || e.attr("fill") == "#FFFFFF" {
            continue;
        }
        if px(e, "width") == 14 && px(e, "height") == 10 && els[i + 1].name == "text" {
            legend.push((e.attr("fill").to_string(), els[i + 1].text.clone()));
        } else if px(e, "width") >= 20 && px(e, "height") >= 20 {
            cells.push((-px(e, "y"), px(e, "x"), e.attr("fill").to_string()));
        }
    }
    assert_eq!(cells.len(), n * n, "one rectangle per cell");
    cells.sort();
    SurfaceSvg {
        cells: cells.into_iter().map(|(_, _, c)| c).collect(),
        legend,
    }
}

#[test]
fn a_surface_has_one_rectangle_per_cell_and_a_legend_entry_per_action_that_occurs() {
    let rb = load(&valid_fixture("table2.frb"));
    // pole × fall at shift = right, speed = stands.
    let mut spec = plot::SurfaceSpec {
        x: 2,
        y: 3,
        state: vec![1.0, 0.0, f64::NAN, f64::NAN],
        value: plot::SurfaceValue::Action,
        cells: 12,
        quantise: false,
    };
    let svg = plot::surface(&rb, &spec).unwrap();
    assert_eq!(svg, plot::surface(&rb, &spec).unwrap(), "same bytes");
    let s = surface_svg(&svg, 12);
    let used: std::collections::BTreeSet<&String> = s.cells.iter().collect();
    let swatches: std::collections::BTreeSet<&String> = s.legend.iter().map(|(c, _)| c).collect();
    assert_eq!(
        used, swatches,
        "a legend entry per colour used, and no other"
    );
    assert_eq!(s.legend.len(), used.len());
    assert!(used.len() >= 2, "{used:?}");
    for (_, text) in &s.legend {
        let name = text.split(" (").next().unwrap();
        assert!(rb.action.term_named(name).is_some(), "{text}");
    }
    let els = elements(&svg);
    for text in [
        "greedy force at shift = right, speed = stands (12×12 cells)",
        "pole pos (pole)",
        "pole fall (fall)",
        "right10 (full right)",
    ] {
        assert!(els.iter().any(|e| e.text == text), "{text}");
    }
    // The axes: the terms (and rules), padded by one grid step, within the universe.
    assert_eq!(
        plot::surface_axis(&rb, 2),
        -0.2094 - 0.0524..0.2094 + 0.0524
    );
    assert_eq!(plot::surface_axis(&rb, 3), -3.0..3.0);

    spec.value = plot::SurfaceValue::Q;
    let svg = plot::surface(&rb, &spec).unwrap();
    assert_eq!(svg, plot::surface(&rb, &spec).unwrap(), "same bytes");
    let s = surface_svg(&svg, 12);
    assert!(s.legend.is_empty());
    let shades: std::collections::BTreeSet<&String> = s.cells.iter().collect();
    assert!(shades.len() > 12, "a continuous scale: {}", shades.len());
    let els = elements(&svg);
    assert!(els.iter().any(|e| e.name == "text" && e.text == "best q"));
    let ticks = els
        .iter()
        .filter(|e| e.name == "text" && e.text.parse::<f64>().is_ok())
        .count();
    assert!(ticks > 12, "labelled axes and colour bar: {ticks}");

    spec.y = 2;
    assert!(
        plot::surface(&rb, &spec).is_err(),
        "the same dimension twice"
    );
}

#[test]
fn the_greedy_action_of_each_cell_is_what_infer_answers_at_its_centre() {
    let dir = tempfile::tempdir().unwrap();
    let cp = crate::cli::reference_cartpole(dir.path());
    let rb = load(&cp);
    let (cp, svg) = (cp.to_str().unwrap(), dir.path().join("s.svg"));
    let n = 10;
    let args = [
        "plot",
        "surface",
        cp,
        "--x",
        "pole",
        "--y",
        "fall",
        "--fix",
        "shift=right,speed=0",
        "--resolution",
        "10",
        "-o",
        svg.to_str().unwrap(),
    ];
    succeed(&args);
    let text = std::fs::read_to_string(&svg).unwrap();
    succeed(&args);
    assert_eq!(text, std::fs::read_to_string(&svg).unwrap(), "same bytes");
    let s = surface_svg(&text, n);
    let action_of: HashMap<&str, &str> = s
        .legend
        .iter()
        .map(|(c, t)| (c.as_str(), t.split(" (").next().unwrap()))
        .collect();
    assert!(action_of.len() >= 3, "{action_of:?}");
    let plotted: Vec<&str> = s.cells.iter().map(|c| action_of[c.as_str()]).collect();
    // The cell centres, as documented: start + (i + 0.5) · (end - start) / n.
    let centre = |k: usize, i: usize| {
        let r = plot::surface_axis(&rb, k);
        r.start + (i as f64 + 0.5) * (r.end - r.start) / n as f64
    };
    let mut csv = String::from("shift,speed,pole,fall\n");
    for j in 0..n {
        for i in 0..n {
            csv.push_str(&format!("1,0,{},{}\n", centre(2, i), centre(3, j)));
        }
    }
    let queries = dir.path().join("q.csv");
    std::fs::write(&queries, csv).unwrap();
    let out = friq(&["infer", cp, "--csv", queries.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0));
    let answers = String::from_utf8(out.stdout).unwrap();
    let mut lines = answers.lines();
    assert!(lines.next().unwrap().ends_with(",best"));
    for (k, line) in lines.enumerate() {
        // Each row ends with the best action.
        let best = line.rsplit(',').next().unwrap();
        assert_eq!(plotted[k], best, "cell {k}");
    }
    for (i, j) in [(0, 0), (4, 4), (5, 2), (7, 8), (9, 9), (2, 6)] {
        let at = format!(
            "shift=1,speed=stands,pole={},fall={}",
            centre(2, i),
            centre(3, j)
        );
        let out = friq(&["infer", cp, "--at", &at]);
        let text = String::from_utf8_lossy(&out.stdout);
        let cell = plotted[j * n + i];
        assert!(
            text.contains(&format!("best action: {cell}\n")),
            "cell ({i}, {j}) shows {cell}; infer --at {at}:\n{text}"
        );
    }
}

#[test]
fn surface_arguments_are_checked_with_helpful_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.svg");
    let out = out.to_str().unwrap();
    let fails = |extra: &[&str], wanted: &[&str]| {
        let mut args = vec![
            "plot",
            "surface",
            "tests/fixtures/valid/table2.frb",
            "-o",
            out,
        ];
        args.extend_from_slice(extra);
        let o = friq(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        for w in wanted {
            assert!(err.contains(w), "{args:?}: wanted {w:?} in\n{err}");
        }
    };
    let fix = ["--fix", "shift=right,speed=0"];
    fails(
        &[&["--x", "polee", "--y", "fall"][..], &fix].concat(),
        &["unknown state dimension `polee`", "did you mean `pole`?"],
    );
    fails(
        &[&["--x", "force", "--y", "fall"][..], &fix].concat(),
        &[
            "`force` is the action",
            "`shift`, `speed`, `pole` or `fall`",
        ],
    );
    fails(
        &["--x", "pole", "--y", "fall"],
        &[
            "`shift` and `speed` are neither plotted nor fixed",
            "add `--fix shift=VALUE,speed=VALUE`",
        ],
    );
    fails(
        &["--x", "pole", "--y", "fall", "--fix", "shift=1"],
        &[
            "`speed` is neither plotted nor fixed",
            "add `--fix speed=VALUE`",
        ],
    );
    fails(
        &[
            "--x",
            "pole",
            "--y",
            "fall",
            "--fix",
            "shift=1,speed=0,fall=1",
        ],
        &["`fall` is plotted on the y axis and cannot be fixed too"],
    );
    fails(
        &["--x", "pole", "--y", "fall", "--fix", "shift=1,sped=0"],
        &["unknown dimension `sped`", "did you mean `speed`?"],
    );
    fails(
        &["--x", "pole", "--y", "fall", "--fix", "shift=1,speed=stand"],
        &[
            "`stand` is neither a number nor a term of `speed`",
            "did you mean `stands`?",
        ],
    );
    fails(
        &[
            "--x",
            "pole",
            "--y",
            "pole",
            "--fix",
            "shift=1,speed=0,fall=1",
        ],
        &["`--x` and `--y` are both `pole`"],
    );
    assert!(!std::path::Path::new(out).exists(), "nothing written");
    // Repeated `--fix` adds up.
    succeed(&[
        "plot",
        "surface",
        "tests/fixtures/valid/table2.frb",
        "--x",
        "pole",
        "--y",
        "fall",
        "--fix",
        "shift=right",
        "--fix",
        "speed=0",
        "--value",
        "q",
        "--resolution",
        "5",
        "-o",
        out,
    ]);
    surface_svg(&std::fs::read_to_string(out).unwrap(), 5);
}

/// A polyline's points in pixels.
fn points(e: &Element) -> Vec<(f64, f64)> {
    e.attr("points")
        .split_whitespace()
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

/// Every tick mark (a short black segment) has a label: a text within 25 pixels.
fn assert_every_tick_is_labelled(els: &[Element], what: &str) {
    let labels: Vec<(f64, f64)> = els
        .iter()
        .filter(|e| e.name == "text" && !e.text.is_empty())
        .map(|e| (e.attr("x").parse().unwrap(), e.attr("y").parse().unwrap()))
        .collect();
    let ticks = els.iter().filter(|e| {
        let p = points(e);
        e.name == "polyline"
            && e.attr("stroke") == "#000000"
            && p.len() == 2
            && (p[0].0 - p[1].0).abs() + (p[0].1 - p[1].1).abs() <= 6.0
    });
    let mut n = 0;
    for tick in ticks {
        n += 1;
        let p = points(tick);
        let (x, y) = ((p[0].0 + p[1].0) / 2.0, (p[0].1 + p[1].1) / 2.0);
        assert!(
            labels.iter().any(|(lx, ly)| (lx - x).hypot(ly - y) <= 25.0),
            "{what}: the tick at ({x}, {y}) has no label"
        );
    }
    assert!(n > 5, "{what}: {n} ticks");
}

#[test]
fn partitions_span_the_terms_with_the_scaling_below_and_every_tick_labelled() {
    let rb = load(&crate::common::root().join("rulebases/cartpole.frb"));
    for (i, dim) in rb.dimensions().enumerate() {
        let els = elements(&plot::partition(&rb, i).unwrap());
        let what = &dim.name;
        let terms: Vec<(f64, f64)> = els
            .iter()
            .filter(|e| e.name == "polyline" && e.attr("stroke") == TERM)
            .flat_map(points)
            .collect();
        let (lo, hi) = terms.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
            (lo.min(p.0), hi.max(p.0))
        });
        // The x axes (long horizontal black lines, one per panel) end at the outer terms.
        let axes: Vec<Vec<(f64, f64)>> = els
            .iter()
            .filter(|e| e.name == "polyline" && e.attr("stroke") == "#000000")
            .map(points)
            .filter(|p| p.len() == 2 && p[0].1 == p[1].1 && p[1].0 - p[0].0 > 100.0)
            .collect();
        assert_eq!(axes.len(), 2, "{what}: two panels");
        for axis in &axes {
            assert!(
                (axis[0].0 - lo).abs() <= 1.0 && (axis[1].0 - hi).abs() <= 1.0,
                "{what}: axis {axis:?}, terms from {lo} to {hi}"
            );
        }
        // The scaling line lies below every term line: it hides no term's top.
        let scaling = els
            .iter()
            .find(|e| e.name == "polyline" && e.attr("stroke") == SCALING)
            .unwrap();
        let lowest_term = terms.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        assert!(
            points(scaling).iter().all(|p| p.1 > lowest_term),
            "{what}: the scaling line is on its own panel"
        );
        assert_every_tick_is_labelled(&els, what);
    }
    // Units on the axes.
    let pole = elements(&plot::partition(&rb, 2).unwrap());
    assert!(pole.iter().any(|e| e.text == "pole pos (pole, rad)"));
    let speed = elements(&plot::partition(&rb, 1).unwrap());
    assert!(speed.iter().any(|e| e.text == "speed (m/s)"));
}

#[test]
fn surface_cells_leave_no_seams_and_the_colour_bar_labels_keep_off_the_bar() {
    let rb = load(&valid_fixture("table2.frb"));
    let spec = plot::SurfaceSpec {
        x: 2,
        y: 3,
        state: vec![1.0, 0.0, f64::NAN, f64::NAN],
        value: plot::SurfaceValue::Q,
        cells: 12,
        quantise: false,
    };
    let els = elements(&plot::surface(&rb, &spec).unwrap());
    let px = |e: &Element, k: &str| e.attr(k).parse::<i32>().unwrap();
    let mut cells: Vec<(i32, i32, i32, i32)> = els
        .iter()
        .filter(|e| e.name == "rect" && px(e, "width") >= 20 && px(e, "height") >= 20)
        .filter(|e| e.attr("fill") != "#FFFFFF")
        .map(|e| (px(e, "x"), px(e, "y"), px(e, "width"), px(e, "height")))
        .collect();
    assert_eq!(cells.len(), 144);
    cells.sort();
    let xs: std::collections::BTreeSet<i32> = cells.iter().map(|c| c.0).collect();
    let ys: std::collections::BTreeSet<i32> = cells.iter().map(|c| c.1).collect();
    let x_end = cells.iter().map(|c| c.0 + c.2).max().unwrap();
    for &(x, y, w, h) in &cells {
        // Each cell reaches into the next cell on the right and the one above it (in pixels,
        // up is a smaller y): abutting edges would show the background at some zooms.
        match xs.range(x + 1..).next() {
            Some(next_x) => assert!(x + w > *next_x, "a seam right of ({x}, {y})"),
            None => assert_eq!(x + w, x_end),
        }
        if let Some(below_y) = ys.range(y + 1..).next() {
            assert!(y + h > *below_y, "a seam under ({x}, {y})");
        }
    }
    // The colour bar: its labels start at least 5 pixels right of the bar.
    let bar_right = els
        .iter()
        .filter(|e| e.name == "rect" && px(e, "width") < 40 && px(e, "height") < 10)
        .map(|e| px(e, "x") + px(e, "width"))
        .max()
        .unwrap();
    let bar_labels: Vec<i32> = els
        .iter()
        .filter(|e| e.name == "text" && e.text.parse::<f64>().is_ok())
        .map(|e| e.attr("x").parse::<i32>().unwrap())
        .filter(|x| *x > bar_right - 40)
        .collect();
    assert!(bar_labels.len() > 3, "{bar_labels:?}");
    assert!(
        bar_labels.iter().all(|x| *x >= bar_right + 5),
        "bar ends at {bar_right}, labels at {bar_labels:?}"
    );
}

#[test]
fn the_quantised_surface_is_the_policy_friq_infer_policy_gives() {
    // Each cell's colour is the action `friq infer --policy` takes at the cell's centre: the
    // surface the report shows is the controller's, not the raw interpolation.
    let path = valid_fixture("table2.frb");
    let rb = load(&path);
    let n = 12;
    let spec = plot::SurfaceSpec {
        x: 2,
        y: 3,
        state: vec![1.0, 0.0, f64::NAN, f64::NAN],
        value: plot::SurfaceValue::Action,
        cells: n,
        quantise: true,
    };
    let quantised = plot::surface(&rb, &spec).unwrap();
    let raw = plot::surface(
        &rb,
        &plot::SurfaceSpec {
            quantise: false,
            ..spec.clone()
        },
    )
    .unwrap();
    assert_ne!(quantised, raw, "the grid changes what the cells show");
    let s = surface_svg(&quantised, n);
    let label: HashMap<&String, &String> = s.legend.iter().map(|(c, l)| (c, l)).collect();
    let (xr, yr) = (plot::surface_axis(&rb, 2), plot::surface_axis(&rb, 3));
    let centre = |r: &std::ops::Range<f64>, i: usize| {
        r.start + (i as f64 + 0.5) * (r.end - r.start) / n as f64
    };
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("q.csv");
    let mut text = String::from("shift,speed,pole,fall\n");
    // Cells are sorted bottom row first, left to right (surface_svg).
    for j in 0..n {
        for i in 0..n {
            text.push_str(&format!("1,0,{},{}\n", centre(&xr, i), centre(&yr, j)));
        }
    }
    std::fs::write(&csv, text).unwrap();
    let o = friq(&[
        "infer",
        path.to_str().unwrap(),
        "--policy",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let out = String::from_utf8(o.stdout).unwrap();
    let best: Vec<&str> = out
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap())
        .collect();
    assert_eq!(best.len(), n * n);
    for (k, colour) in s.cells.iter().enumerate() {
        // Legend entries read "TERM (phrase)".
        let term = label[colour].split(" (").next().unwrap();
        assert_eq!(term, best[k], "cell {k}");
    }
}

/// Issue 24 item 11: the first term's name keeps off the y axis (horizontal names start
/// right of it; rotated ones, centred on their term, keep half the font's height clear).
#[test]
fn the_first_term_name_does_not_overlap_the_y_axis() {
    for seed in ["cartpole.frb", "mountaincar.frb", "acrobot.frb"] {
        let rb = load(&crate::common::root().join("rulebases").join(seed));
        for (i, dim) in rb.dimensions().enumerate() {
            let els = elements(&plot::partition(&rb, i).unwrap());
            let lo = els
                .iter()
                .filter(|e| e.name == "polyline" && e.attr("stroke") == TERM)
                .flat_map(points)
                .fold(f64::MAX, |lo, p| lo.min(p.0));
            let first = &dim.terms[0].name;
            let name = els
                .iter()
                .find(|e| e.name == "text" && &e.text == first)
                .unwrap_or_else(|| panic!("{seed} {}: no name {first}", dim.name));
            let x: f64 = name.attr("x").parse().unwrap();
            let left = if name.attr("transform").contains("rotate") {
                x - 6.0
            } else if name.attr("text-anchor") == "start" {
                x
            } else {
                continue; // centred: it cannot reach the axis (the anchor would be `start`)
            };
            assert!(
                left >= lo + 1.0,
                "{seed} {}: `{first}` reaches {left}, the axis is at {lo}",
                dim.name
            );
        }
    }
}
