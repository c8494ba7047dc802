//! `replay.html`: written into every run folder (of `run` and `sweep --keep-runs`) unless
//! `--no-replay`, rebuilt byte for byte by `mm-sim replay DIR`, its embedded JSON holds the
//! expected frames, the drawn EE is the model's FK EE (= `trajectory.csv`'s), its size
//! stays bounded, and `mm-sim replay` follows the error contract (exit code 2, one line
//! naming the folder or file).

use mm_sim::output::frames::FrameExport;
use mm_sim::output::replay::{self, ReplayMeta, ReplayRecorder};
use mm_sim::run::Simulation;
use mm_sim::scenario;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn mm_sim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mm-sim"))
        .args(args)
        .output()
        .expect("mm-sim runs")
}

fn ok(args: &[&str]) -> String {
    let out = mm_sim(args);
    assert!(
        out.status.success(),
        "mm-sim {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn err_line(args: &[&str]) -> String {
    let out = mm_sim(args);
    assert_eq!(out.status.code(), Some(2), "mm-sim {args:?}");
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "{err:?}");
    err.trim_end().to_string()
}

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mm_sim_replay_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A copy of the shipped scenario `rel` (`NAME` or `blocks/NAME`) with duration `d` s in
/// `dir`; a relative `file = "…"` is made absolute so the copy still finds it.
fn short_copy(rel: &str, dir: &Path, d: f64) -> PathBuf {
    let src = scenarios().join(format!("{rel}.toml"));
    let text = std::fs::read_to_string(&src).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        if line.starts_with("duration = ") {
            out.push_str(&format!("duration = {d}\n"));
        } else if let Some(f) = line.strip_prefix("file = \"") {
            let f = f.trim_end_matches('"');
            let abs = src.parent().unwrap().join(f);
            out.push_str(&format!("file = {:?}\n", abs.display().to_string()));
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    let name = Path::new(rel).file_name().unwrap().to_str().unwrap();
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, out).unwrap();
    p
}

/// The JSON embedded in a page.
fn data_of(page: &str) -> serde_json::Value {
    let start = page
        .find("<script id=\"mm-data\" type=\"application/json\">")
        .expect("data element");
    let rest = &page[start..];
    let open = rest.find('>').unwrap() + 1;
    let close = rest.find("</script>").unwrap();
    serde_json::from_str(&rest[open..close]).expect("the embedded JSON parses")
}

/// `trajectory.csv` as (header, rows).
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn run_writes_replay_and_scenario_by_default_and_no_replay_skips_the_page() {
    let dir = tmp("default");
    let f = short_copy("fig5_13_wall_block", &dir, 1.0);
    let out = dir.join("out");
    ok(&["run", f.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let run = out.join("fig5_13_wall_block");
    assert!(run.join("replay.html").is_file());
    assert_eq!(
        std::fs::read_to_string(run.join("scenario.toml")).unwrap(),
        std::fs::read_to_string(&f).unwrap(),
        "scenario.toml is the source of the run"
    );
    let out2 = dir.join("out2");
    ok(&[
        "run",
        f.to_str().unwrap(),
        "--out",
        out2.to_str().unwrap(),
        "--no-replay",
    ]);
    let run2 = out2.join("fig5_13_wall_block");
    assert!(run2.join("trajectory.csv").is_file());
    assert!(run2.join("scenario.toml").is_file());
    assert!(!run2.join("replay.html").exists(), "--no-replay");
    // The page can still be made afterwards: the same frames as the other run's page (the
    // runs differ only in their wall-clock times).
    let printed = ok(&["replay", run2.to_str().unwrap()]);
    assert_eq!(
        printed.trim(),
        run2.join("replay.html").display().to_string()
    );
    let page = |d: &Path| data_of(&std::fs::read_to_string(d.join("replay.html")).unwrap());
    let (mut a, mut b) = (page(&run), page(&run2));
    for d in [&mut a, &mut b] {
        for k in ["wall_time_s", "realtime_factor"] {
            d["summary"].as_object_mut().unwrap().remove(k);
        }
    }
    assert_eq!(a, b);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn replay_dir_rebuilds_the_page_byte_identically_for_every_model() {
    let dir = tmp("rebuild");
    let input = dir.join("in");
    std::fs::create_dir_all(&input).unwrap();
    let cases = [
        ("fig5_13_wall_block", 2.0),
        ("e1_smooth", 1.0),
        ("ridgeback_ur10_wall_dynamic", 0.5),
        ("blocks/urdf_file", 0.5),
    ];
    for (rel, d) in cases {
        short_copy(rel, &input, d);
    }
    let out = dir.join("out");
    ok(&[
        "run",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    for (rel, _) in cases {
        let name = Path::new(rel).file_name().unwrap().to_str().unwrap();
        let run = out.join(name);
        let page = std::fs::read(run.join("replay.html")).unwrap();
        std::fs::remove_file(run.join("replay.html")).unwrap();
        ok(&["replay", run.to_str().unwrap()]);
        let again = std::fs::read(run.join("replay.html")).unwrap();
        assert!(page == again, "{name}: the rebuilt page differs");
        if name == "urdf_file" {
            assert!(run.join("robot.urdf").is_file(), "the URDF is kept");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn embedded_json_parses_and_has_one_frame_per_stride_and_the_last_step() {
    let dir = tmp("frames");
    // 2.05 s at 0.01 s: 205 rows, stride 2, frames at rows 0, 2, …, 204 = 103 frames.
    let f = short_copy("fig5_13_wall_block", &dir, 2.05);
    // 0.5 s at 0.002 s: 250 rows, stride 10, rows 0 … 240 and the last row 249 = 26 frames.
    let g = short_copy("ridgeback_ur10_wall_dynamic", &dir, 0.5);
    let out = dir.join("out");
    for (file, name, rows, stride, frames) in [
        (&f, "fig5_13_wall_block", 205, 2, 103),
        (&g, "ridgeback_ur10_wall_dynamic", 250, 10, 26),
    ] {
        ok(&[
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let run = out.join(name);
        let d = data_of(&std::fs::read_to_string(run.join("replay.html")).unwrap());
        let (_, csv) = read_csv(&run.join("trajectory.csv"));
        assert_eq!(csv.len(), rows, "{name}: the CSV is not decimated");
        assert_eq!(d["stride"], stride, "{name}");
        assert_eq!(d["frames"], frames, "{name}");
        let n = frames as usize;
        let np = d["names"].as_array().unwrap().len();
        let dims = d["dims"].as_u64().unwrap() as usize;
        assert_eq!(d["t"].as_array().unwrap().len(), n);
        assert_eq!(d["pts"].as_array().unwrap().len(), n * np * dims);
        assert_eq!(d["base"].as_array().unwrap().len(), n * 3);
        assert_eq!(d["rho"].as_array().unwrap().len(), n * 6);
        assert_eq!(d["err"].as_array().unwrap().len(), n);
        // The last frame is the last control step.
        let t_last = d["t"][n - 1].as_f64().unwrap() * 1e-4;
        assert!((t_last - csv[rows - 1][0]).abs() < 1e-9, "{name}: {t_last}");
        assert_eq!(d["name"], name);
        assert_eq!(d["summary"]["name"], name);
        assert!(!d["walls"].as_array().unwrap().is_empty());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn page_ee_equals_trajectory_csv_ee_within_the_display_rounding() {
    let dir = tmp("ee");
    let input = dir.join("in");
    std::fs::create_dir_all(&input).unwrap();
    for (rel, d) in [
        ("fig5_13_wall_block", 3.0),
        ("e1_smooth", 1.0),
        ("ridgeback_ur10_wall_dynamic", 0.5),
    ] {
        short_copy(rel, &input, d);
    }
    let out = dir.join("out");
    ok(&[
        "run",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    for name in [
        "fig5_13_wall_block",
        "e1_smooth",
        "ridgeback_ur10_wall_dynamic",
    ] {
        let run = out.join(name);
        let d = data_of(&std::fs::read_to_string(run.join("replay.html")).unwrap());
        let (header, csv) = read_csv(&run.join("trajectory.csv"));
        let col = |c: &str| header.iter().position(|h| h == c).unwrap();
        let (ex, ey, ez, rho) = (col("ee_x"), col("ee_y"), col("ee_z"), col("rho"));
        let stride = d["stride"].as_u64().unwrap() as usize;
        let np = d["names"].as_array().unwrap().len();
        let dims = d["dims"].as_u64().unwrap() as usize;
        let ee = d["ee"].as_u64().unwrap() as usize;
        let n = d["frames"].as_u64().unwrap() as usize;
        let at = |key: &str, i: usize| d[key][i].as_f64().unwrap() * 1e-4;
        for f in 0..n {
            let row = &csv[(f * stride).min(csv.len() - 1)];
            let base = (f * np + ee) * dims;
            let mut drawn = [0.0; 3];
            for k in 0..dims {
                drawn[k] = at("pts", base + k);
            }
            for (k, c) in [ex, ey, ez].into_iter().enumerate() {
                assert!(
                    (drawn[k] - row[c]).abs() <= 0.5e-4 + 1e-12,
                    "{name} frame {f}: drawn EE {drawn:?}, csv {}",
                    row[c]
                );
            }
            // ρ is the horizontal distance of the EE from the exported ρ centre (planar:
            // the signed x offset).
            let rc: Vec<f64> = (0..dims).map(|k| at("rc", f * dims + k)).collect();
            let r = if dims == 2 {
                drawn[0] - rc[0]
            } else {
                (drawn[0] - rc[0]).hypot(drawn[1] - rc[1])
            };
            assert!(
                (r - row[rho]).abs() <= 2e-4,
                "{name} frame {f}: ρ {r} vs {}",
                row[rho]
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn loaded(rel: &str, duration: f64) -> scenario::LoadedScenario {
    let mut l = scenario::load(&scenarios().join(format!("{rel}.toml"))).unwrap();
    l.scenario.duration = duration;
    l.source = None;
    l
}

#[test]
fn frame_export_ee_equals_the_fk_ee_of_every_step() {
    for (rel, d) in [
        ("fig5_13_wall_block", 3.0),
        ("e1_smooth", 1.0),
        ("ridgeback_ur10_wall_dynamic", 0.3),
        ("blocks/urdf_file", 0.3),
    ] {
        let l = loaded(rel, d);
        let mut sim = Simulation::build(&l).unwrap();
        let trace = sim.run(&mut |_| {}).unwrap();
        let mut f = FrameExport::new(sim.model());
        let (e, r) = (trace.col("ee_x"), trace.col("rho"));
        let nq = trace.nq();
        for k in 0..trace.len() {
            let row = trace.row(k);
            f.update(&row[1..1 + nq]).unwrap();
            for c in 0..3 {
                assert!(
                    (f.ee()[c] - row[e + c]).abs() <= 1e-12,
                    "{rel} step {k}: {} vs {}",
                    f.ee()[c],
                    row[e + c]
                );
            }
            let (p, o) = (f.ee(), f.rho_center());
            let rho = if nq == 3 {
                p.x - o.x
            } else {
                (p.x - o.x).hypot(p.y - o.y)
            };
            assert!(
                (rho - row[r]).abs() <= 1e-9,
                "{rel} step {k}: ρ {rho} vs {}",
                row[r]
            );
        }
    }
}

#[test]
fn page_of_a_60_s_run_stays_under_2_mb() {
    // The 9-DoF robot (the most frames per step) at 500 Hz for 60 s, every quantity moving
    // over its whole range (worst case for the digits).
    let l = loaded("ridgeback_ur10_wall_dynamic", 60.0);
    let sim = Simulation::build(&l).unwrap();
    let layout = sim.layout();
    let columns = layout.columns(sim.command_label());
    let steps = sim.steps();
    assert_eq!(steps, 30_000);
    let mut rec = ReplayRecorder::new(sim.model(), &columns, sim.control_dt(), steps).unwrap();
    let mut row = vec![0.0; layout.ncols()];
    for k in 0..steps {
        let t = k as f64 * sim.control_dt();
        for (i, x) in row.iter_mut().enumerate() {
            *x = 3.0 * (0.37 * t + i as f64).sin() + 0.123_456_789 * i as f64;
        }
        row[0] = t;
        rec.add(&row).unwrap();
    }
    let meta = ReplayMeta::new(&sim.name, &l.scenario, "{\"name\": \"x\"}").unwrap();
    let page = replay::page(&meta, &mut rec);
    let d = data_of(&page);
    // Rows 0, 10, …, 29 990 and the last one.
    assert_eq!(d["frames"], 3001);
    assert!(page.len() < 2_000_000, "{} bytes", page.len());
}

#[test]
fn replay_errors_name_the_folder_or_the_file() {
    let dir = tmp("errors");
    let e = err_line(&["replay", dir.join("nope").to_str().unwrap()]);
    assert!(e.contains("nope") && e.contains("no such folder"), "{e}");
    let e = err_line(&["replay", dir.to_str().unwrap()]);
    assert!(e.contains("not a run folder"), "{e}");
    let f = short_copy("fig5_13_wall_block", &dir, 0.3);
    let out = dir.join("out");
    ok(&["run", f.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let run = out.join("fig5_13_wall_block");
    let run_s = run.to_str().unwrap();
    let csv = std::fs::read_to_string(run.join("trajectory.csv")).unwrap();
    // A corrupt cell: the file and line are named.
    let mut bad = csv.clone();
    let third = bad.match_indices('\n').nth(2).unwrap().0;
    bad.insert(third + 1, 'x');
    std::fs::write(run.join("trajectory.csv"), &bad).unwrap();
    let e = err_line(&["replay", run_s]);
    assert!(e.contains("trajectory.csv") && e.contains("line 4"), "{e}");
    std::fs::remove_file(run.join("trajectory.csv")).unwrap();
    let e = err_line(&["replay", run_s]);
    assert!(e.contains("trajectory.csv") && e.contains("missing"), "{e}");
    std::fs::write(run.join("trajectory.csv"), &csv).unwrap();
    let summary = std::fs::read_to_string(run.join("summary.json")).unwrap();
    std::fs::write(run.join("summary.json"), "{\"name\": ").unwrap();
    let e = err_line(&["replay", run_s]);
    assert!(e.contains("summary.json") && e.contains("JSON"), "{e}");
    std::fs::write(run.join("summary.json"), &summary).unwrap();
    let toml = std::fs::read_to_string(run.join("scenario.toml")).unwrap();
    std::fs::write(run.join("scenario.toml"), "model = 3\n").unwrap();
    let e = err_line(&["replay", run_s]);
    assert!(e.contains("scenario.toml"), "{e}");
    std::fs::remove_file(run.join("scenario.toml")).unwrap();
    let e = err_line(&["replay", run_s]);
    assert!(e.contains("scenario.toml") && e.contains("missing"), "{e}");
    std::fs::write(run.join("scenario.toml"), &toml).unwrap();
    ok(&["replay", run_s]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sweep_keep_runs_writes_pages_unless_no_replay() {
    let dir = tmp("sweep");
    let f = short_copy("fig5_13_wall_block", &dir, 0.5);
    for (flag, page) in [(None, true), (Some("--no-replay"), false)] {
        let out = dir.join(if page { "with" } else { "without" });
        let mut args = vec![
            "sweep",
            f.to_str().unwrap(),
            "--vary",
            "controller.force_law.k_i=0.01,0.02",
            "--keep-runs",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(flag);
        ok(&args);
        for i in ["0000", "0001"] {
            let run = out.join("runs").join(i).join("fig5_13_wall_block");
            assert!(run.join("trajectory.csv").is_file(), "{run:?}");
            assert_eq!(run.join("replay.html").is_file(), page, "{run:?}");
            // The kept source is the overridden one.
            let src = std::fs::read_to_string(run.join("scenario.toml")).unwrap();
            let k_i = if i == "0000" {
                "k_i = 0.01"
            } else {
                "k_i = 0.02"
            };
            assert!(src.contains(k_i), "{src}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A short fig5_13 run in `dir/out`; returns its run folder.
fn short_run(dir: &Path) -> PathBuf {
    let f = short_copy("fig5_13_wall_block", dir, 0.3);
    let out = dir.join("out");
    ok(&["run", f.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    out.join("fig5_13_wall_block")
}

#[test]
fn hostile_strings_cannot_leave_the_data_element_and_only_the_pages_script_may_run() {
    let dir = tmp("hostile");
    let run = short_run(&dir);
    let hostile = "<!--<script>alert(1)</script>\u{202E}&amp;";
    let summary = std::fs::read_to_string(run.join("summary.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&summary).unwrap();
    v["name"] = serde_json::Value::String(hostile.into());
    std::fs::write(run.join("summary.json"), v.to_string()).unwrap();
    ok(&["replay", run.to_str().unwrap()]);
    let page = std::fs::read_to_string(run.join("replay.html")).unwrap();
    let start = page.find("<script id=\"mm-data\"").unwrap();
    let data_text = &page[start..][page[start..].find('>').unwrap() + 1..];
    let data_text = &data_text[..data_text.find("</script>").unwrap()];
    assert!(
        !data_text.contains('<') && !data_text.contains('>') && !data_text.contains('&'),
        "raw markup characters in the data element"
    );
    let d = data_of(&page);
    // The name arrives intact but for the bidirectional override, neutralised.
    assert_eq!(
        d["summary"]["name"].as_str().unwrap(),
        hostile.replace('\u{202E}', "\u{FFFD}")
    );
    assert_eq!(
        page.matches("<script").count(),
        2,
        "the data element and the page's script"
    );
    assert!(
        page.contains("http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; script-src 'sha256-"),
        "no CSP"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_description_with_bidi_controls_or_over_1000_characters_is_rejected() {
    let dir = tmp("desc");
    let f = short_copy("fig5_13_wall_block", &dir, 0.3);
    let text = std::fs::read_to_string(&f).unwrap();
    let start = text.find("description = ").unwrap();
    let end = start + text[start..].find('\n').unwrap();
    for (bad, why) in [
        ("description = \"abc\u{202E}def\"".to_string(), "U+202E"),
        (
            format!("description = \"{}\"", "x".repeat(1001)),
            "more than 1000",
        ),
    ] {
        let t = format!("{}{bad}{}", &text[..start], &text[end..]);
        std::fs::write(&f, t).unwrap();
        let e = err_line(&["check", f.to_str().unwrap()]);
        assert!(e.contains("description") && e.contains(why), "{e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn replay_writes_no_symbolic_link_and_reads_only_a_regular_csv() {
    let dir = tmp("links");
    let run = short_run(&dir);
    let run_s = run.to_str().unwrap();
    // replay.html a link to another file: the link is replaced, its target untouched.
    let target = dir.join("precious.txt");
    std::fs::write(&target, "keep me").unwrap();
    std::fs::remove_file(run.join("replay.html")).unwrap();
    std::os::unix::fs::symlink(&target, run.join("replay.html")).unwrap();
    ok(&["replay", run_s]);
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me");
    let meta = std::fs::symlink_metadata(run.join("replay.html")).unwrap();
    assert!(meta.is_file() && !meta.file_type().is_symlink());
    // trajectory.csv a FIFO (a reader would wait forever) or a device: refused at once.
    let csv = std::fs::read_to_string(run.join("trajectory.csv")).unwrap();
    std::fs::remove_file(run.join("trajectory.csv")).unwrap();
    let fifo = Command::new("mkfifo")
        .arg(run.join("trajectory.csv"))
        .status()
        .unwrap();
    assert!(fifo.success());
    let e = err_line(&["replay", run_s]);
    assert!(
        e.contains("trajectory.csv") && e.contains("not a regular file"),
        "{e}"
    );
    std::fs::remove_file(run.join("trajectory.csv")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", run.join("trajectory.csv")).unwrap();
    let e = err_line(&["replay", run_s]);
    assert!(e.contains("not a regular file"), "{e}");
    std::fs::remove_file(run.join("trajectory.csv")).unwrap();
    std::fs::write(run.join("trajectory.csv"), &csv).unwrap();
    ok(&["replay", run_s]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn replay_checks_the_time_column_accepts_a_bom_and_a_final_newline_and_marks_a_cut_csv() {
    let dir = tmp("csvrules");
    let run = short_run(&dir);
    let run_s = run.to_str().unwrap();
    let csv = std::fs::read_to_string(run.join("trajectory.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    let write = |text: String| std::fs::write(run.join("trajectory.csv"), text).unwrap();
    // A UTF-8 BOM and trailing blank lines are accepted.
    write(format!("\u{FEFF}{csv}\n\n"));
    ok(&["replay", run_s]);
    // Two rows swapped: the later line is named.
    let mut swapped = lines.clone();
    swapped.swap(3, 4);
    write(swapped.join("\n") + "\n");
    let e = err_line(&["replay", run_s]);
    assert!(
        e.contains("line 5") && e.contains("not a finite time after"),
        "{e}"
    );
    // A NaN time cell.
    let mut nan = lines.clone();
    let row = nan[6].to_string();
    let rest = row.split_once(',').unwrap().1;
    let bad = format!("NaN,{rest}");
    nan[6] = &bad;
    write(nan.join("\n") + "\n");
    let e = err_line(&["replay", run_s]);
    assert!(e.contains("line 7") && e.contains("NaN"), "{e}");
    // An empty line inside the table.
    let mut gap = lines.clone();
    gap.insert(5, "");
    write(gap.join("\n") + "\n");
    let e = err_line(&["replay", run_s]);
    assert!(e.contains("line 6 is empty"), "{e}");
    // Cut at a row boundary: the page says so instead of "ok".
    write(lines[..lines.len() / 2].join("\n") + "\n");
    ok(&["replay", run_s]);
    let page = std::fs::read_to_string(run.join("replay.html")).unwrap();
    let status = data_of(&page)["summary"]["status"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(
        status.starts_with("truncated: trajectory.csv ends at t = "),
        "{status}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_decimated_charts_keep_every_peak_of_the_csv() {
    // Fig. 5.12 (the ellipse against two walls, 42 s at 100 Hz): the page keeps one frame
    // in several, but each frame carries its bucket's extremes of |f| and the EE error.
    let dir = tmp("peaks");
    let out = dir.join("out");
    let f = scenarios().join("fig5_12_ellipse_walls.toml");
    ok(&["run", f.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let run = out.join("fig5_12_ellipse_walls");
    let page = std::fs::read_to_string(run.join("replay.html")).unwrap();
    let d = data_of(&page);
    assert!(d["stride"].as_u64().unwrap() > 1, "the page is decimated");
    let (header, rows) = read_csv(&run.join("trajectory.csv"));
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let (fx, fy, fz, e) = (
        col("f_true_x"),
        col("f_true_y"),
        col("f_true_z"),
        col("ee_err"),
    );
    let csv_f = rows
        .iter()
        .map(|r| (r[fx] * r[fx] + r[fy] * r[fy] + r[fz] * r[fz]).sqrt())
        .fold(0.0, f64::max);
    let csv_e = rows.iter().map(|r| r[e]).fold(0.0, f64::max);
    let max_of = |key: &str, unit: f64| {
        d[key]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|v| v.as_i64())
            .max()
            .unwrap() as f64
            * unit
    };
    let page_f = max_of("f_max", 1e-3);
    let page_e = max_of("err_max", 1e-6);
    // The measured force (the sensor model's output) has its own envelope, beside the true one.
    let (mx, my, mz) = (col("f_meas_x"), col("f_meas_y"), col("f_meas_z"));
    let csv_fm = rows
        .iter()
        .map(|r| (r[mx] * r[mx] + r[my] * r[my] + r[mz] * r[mz]).sqrt())
        .fold(0.0, f64::max);
    let page_fm = max_of("fm_max", 1e-3);
    assert!(csv_fm > 1.0, "the sensor measured the contact: {csv_fm}");
    assert!(
        (page_fm - csv_fm).abs() <= 0.5e-3,
        "page {page_fm} N vs csv {csv_fm} N (measured)"
    );
    assert_eq!(
        d["fm"].as_array().unwrap().len(),
        d["f"].as_array().unwrap().len()
    );
    // Joint space per frame: q, v and the command (`tau` here), the last frame the last row.
    let frames = d["t"].as_array().unwrap().len();
    assert_eq!(d["ju_label"], "tau");
    for key in ["jq", "jv", "ju"] {
        assert_eq!(d[key].as_array().unwrap().len(), 3 * frames, "{key}");
    }
    let last = rows.last().unwrap();
    let jq = d["jq"].as_array().unwrap();
    let ju = d["ju"].as_array().unwrap();
    for k in 0..3 {
        let q = jq[3 * (frames - 1) + k].as_i64().unwrap() as f64 * 1e-4;
        assert!((q - last[col(&format!("q{k}"))]).abs() <= 0.5e-4, "q{k}");
        let u = ju[3 * (frames - 1) + k].as_i64().unwrap() as f64 * 1e-3;
        assert!(
            (u - last[col(&format!("tau{k}"))]).abs() <= 0.5e-3,
            "tau{k}"
        );
    }
    assert!(csv_f > 1.0, "a run with contact: {csv_f}");
    assert!(
        (page_f - csv_f).abs() <= 0.5e-3,
        "page {page_f} N vs csv {csv_f} N"
    );
    assert!(
        (page_e - csv_e).abs() <= 0.5e-6,
        "page {page_e} m vs csv {csv_e} m"
    );
    // The frames alone (every stride-th row) would miss the peak: the envelope is needed.
    let frames_f = d["f"]
        .as_array()
        .unwrap()
        .chunks(2)
        .map(|c| {
            let x = c[0].as_f64().unwrap_or(0.0) * 1e-3;
            let y = c[1].as_f64().unwrap_or(0.0) * 1e-3;
            x.hypot(y)
        })
        .fold(0.0, f64::max);
    assert!(frames_f <= page_f + 1e-9);
    let _ = std::fs::remove_dir_all(&dir);
}
