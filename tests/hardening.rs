//! Any bytes in, no crash, nothing silently changed: the regression cases of the hardening
//! issue, each from `tests/fuzz-cases/` (files, or recipes that damage the bundled session
//! record by record), run through the binary: exit 2 (bad input) or 1 (failed output) with
//! one line, or success with what was kept and why; never a panic or an abort.

mod common;

use common::{repo_file, sample, sample_copy, skater, stderr};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Output;

fn case(name: &str) -> PathBuf {
    repo_file(&format!("tests/fuzz-cases/{name}"))
}

/// The run ended as a program should: exit 0, 1 or 2 (no panic: 101; no signal: none).
fn no_crash(out: &Output, what: &str) {
    let code = out.status.code();
    assert!(
        matches!(code, Some(0..=2)),
        "{what}: exit {code:?}\n{}",
        stderr(out)
    );
    assert!(!stderr(out).contains("panicked"), "{what}: {}", stderr(out));
}

/// Refused as bad input: exit 2 with exactly one line on stderr.
fn refused(out: &Output, what: &str) -> String {
    no_crash(out, what);
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "{what}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{what}: {err}");
    err
}

fn import(dir: &Path, flag: &str, file: &Path) -> (Output, PathBuf) {
    let out_file = dir.join("out.mcap");
    let out = skater(&[
        "import".as_ref(),
        flag.as_ref(),
        file.as_os_str(),
        "--mass".as_ref(),
        "70".as_ref(),
        "--out".as_ref(),
        out_file.as_os_str(),
    ]);
    (out, out_file)
}

#[test]
fn times_beyond_the_recording_clock_are_refused_with_their_line() {
    let dir = tempfile::tempdir().unwrap();
    for (flag, file, line) in [
        ("--igps-body", "igps-time-beyond-clock.csv", "line 4"),
        ("--lean-left", "lean-times-beyond-clock.csv", "line 3"),
    ] {
        let (out, written) = import(dir.path(), flag, &case(file));
        let err = refused(&out, file);
        assert!(
            err.contains(line) && err.contains("later than a recording can hold"),
            "{err}"
        );
        assert!(!written.exists());
    }
}

#[test]
fn times_within_a_nanosecond_are_counted_as_duplicates_not_merged_unseen() {
    let dir = tempfile::tempdir().unwrap();
    let (out, written) = import(
        dir.path(),
        "--lean-left",
        &case("lean-sub-nanosecond-times.csv"),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("5 rows") && text.contains("(2 conflicting)"),
        "{text}"
    );
    let (rec, _) = skater::recording::store::load(&written).unwrap();
    let lean = &rec.lean[&skater::model::Side::Left];
    assert_eq!(lean.t, vec![0.5, 1.0, 2.0]);
}

#[test]
fn errors_quote_inputs_short_and_without_control_characters() {
    let dir = tempfile::tempdir().unwrap();
    let (out, _) = import(
        dir.path(),
        "--igps-body",
        &case("igps-control-characters.csv"),
    );
    let err = refused(&out, "control characters");
    assert!(!err.contains('\u{1b}'), "{err:?}");
    assert!(err.len() < 400, "{} bytes: {err:.200}", err.len());
    assert!(
        err.contains("line 3") && err.contains("not a number"),
        "{err}"
    );
}

#[cfg(unix)]
#[test]
fn fifos_and_devices_are_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo.csv");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        let (out, _) = import(dir.path(), "--igps-body", &fifo);
        assert!(refused(&out, "fifo").contains("not a regular file"));
        let out = skater(&["info".as_ref(), fifo.as_os_str()]);
        refused(&out, "info on a fifo");
    }
    let (out, _) = import(dir.path(), "--igps-body", Path::new("/dev/zero"));
    assert!(refused(&out, "/dev/zero").contains("not a regular file"));
}

#[test]
fn plans_whose_numbers_overflow_the_model_are_refused_naming_stroke_and_quantity() {
    let cases: Value =
        serde_json::from_str(&std::fs::read_to_string(case("plans.json")).unwrap()).unwrap();
    let base: Value = serde_json::from_str(
        &std::fs::read_to_string(repo_file("assets/steady-straight.json")).unwrap(),
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    for c in cases["cases"].as_array().unwrap() {
        let mut plan = base.clone();
        let mut at = &mut plan;
        for key in c["path"].as_array().unwrap() {
            at = match key {
                Value::Number(k) => &mut at[k.as_u64().unwrap() as usize],
                Value::String(k) => &mut at[k.as_str()],
                _ => unreachable!(),
            };
        }
        *at = c["value"].clone();
        let path = dir.path().join("plan.json");
        std::fs::write(&path, plan.to_string()).unwrap();
        let csv = dir.path().join("run.csv");
        let out = skater(&[
            "simulate".as_ref(),
            path.as_os_str(),
            "--out".as_ref(),
            csv.as_os_str(),
        ]);
        let what = c["path"].to_string();
        no_crash(&out, &what);
        if out.status.success() {
            let text = std::fs::read_to_string(&csv).unwrap();
            assert!(
                !text.contains("NaN") && !text.contains("inf"),
                "{what}: NaN in the CSV"
            );
            std::fs::remove_file(&csv).unwrap();
        } else {
            let err = refused(&out, &what);
            assert!(!csv.exists(), "{what}: {err}");
        }
    }
    let mut plan = base.clone();
    plan["strokes"][0]["u"]["c0"] = Value::from(1e308);
    let path = dir.path().join("plan.json");
    std::fs::write(&path, plan.to_string()).unwrap();
    let out = skater(&[
        "simulate".as_ref(),
        path.as_os_str(),
        "--out".as_ref(),
        dir.path().join("run.csv").as_os_str(),
    ]);
    let err = refused(&out, "u.c0 = 1e308");
    assert!(err.contains("stroke 0"), "{err}");
}

#[test]
fn a_failing_second_output_leaves_no_first_one() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let summary = dir.path().join("no-such-folder").join("s.json");
    let out = skater(&[
        "simulate".as_ref(),
        repo_file("assets/steady-straight.json").as_os_str(),
        "--out".as_ref(),
        csv.as_os_str(),
        "--summary".as_ref(),
        summary.as_os_str(),
    ]);
    no_crash(&out, "summary into a missing folder");
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(!csv.exists(), "the CSV was left behind");

    // Frames are staged: a GIF that cannot be written leaves no frames folder.
    let frames = dir.path().join("frames");
    let out = skater(&[
        "render".as_ref(),
        sample().as_os_str(),
        "--frames".as_ref(),
        "3:3.2:0.1".as_ref(),
        "--size".as_ref(),
        "64x36".as_ref(),
        "--out".as_ref(),
        frames.as_os_str(),
        "--gif".as_ref(),
        dir.path().join("no-such-folder").join("a.gif").as_os_str(),
    ]);
    no_crash(&out, "gif into a missing folder");
    assert!(!out.status.success());
    assert!(!frames.exists(), "frames were left behind");
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn an_output_that_is_an_input_is_refused_and_the_input_kept() {
    let dir = tempfile::tempdir().unwrap();
    let s = sample_copy(dir.path());
    let before = std::fs::read(&s).unwrap();
    // The input named by itself, through a symbolic link and through a hard link.
    let link = dir.path().join("link.mcap");
    let hard = dir.path().join("hard.mcap");
    std::os::unix::fs::symlink(&s, &link).unwrap();
    std::fs::hard_link(&s, &hard).unwrap();
    let (link, hard) = (link.to_str().unwrap(), hard.to_str().unwrap());
    for onto in [s.as_str(), link, hard] {
        for args in [
            vec!["plan", &s, "--straight", "1", "--out", onto],
            vec![
                "render", &s, "--time", "3", "--size", "64x36", "--out", onto,
            ],
            vec!["fit", &s, "--straight", "1", "--json", onto],
            vec!["fit", &s, "--straight", "1", "--sensitivity", onto],
            vec!["strokes", &s, "--csv", onto],
            vec!["strokes", &s, "--json", onto],
            vec!["strokes", &s, "--png", onto],
            vec!["audit", &s, "--json", onto],
            vec!["export", &s, "--csv", onto],
            vec!["import", "--mass", "70", "--c3d", &s, "--out", onto],
            #[cfg(feature = "rerun")]
            vec!["rerun", &s, "--save", onto],
        ] {
            let out = skater(&args);
            let err = refused(&out, &args.join(" "));
            assert!(err.contains("is also an input"), "{args:?}: {err}");
            assert_eq!(std::fs::read(&s).unwrap(), before, "{args:?}");
        }
    }
    let twice = dir.path().join("twice.json");
    let twice = twice.to_str().unwrap();
    let out = skater(&["fit", &s, "--json", twice, "--sensitivity", twice]);
    assert!(refused(&out, "two outputs on one file").contains("two outputs"));
    assert!(!std::path::Path::new(twice).exists());
    let plan = repo_file("assets/steady-straight.json");
    let copy = dir.path().join("plan.json");
    std::fs::copy(&plan, &copy).unwrap();
    let out = skater(&[
        "simulate".as_ref(),
        copy.as_os_str(),
        "--out".as_ref(),
        copy.as_os_str(),
    ]);
    refused(&out, "simulate onto its plan");
    assert_eq!(std::fs::read(&copy).unwrap(), std::fs::read(&plan).unwrap());
}

#[test]
fn bounds_outside_a_constants_valid_range_are_refused() {
    for bounds in ["alpha=0.5:2", "alpha=-1:0.5", "mu=0:1.5", "k1=-0.1:0.3"] {
        let out = skater(&[
            "fit".as_ref(),
            sample().as_os_str(),
            "--fit".as_ref(),
            "alpha,k1,mu".as_ref(),
            "--bounds".as_ref(),
            bounds.as_ref(),
        ]);
        let err = refused(&out, bounds);
        assert!(err.contains("valid range"), "{bounds}: {err}");
    }
}

#[cfg(feature = "rerun")]
#[test]
fn the_listener_refuses_bad_idle_times_and_a_busy_port_before_creating_its_file() {
    let dir = tempfile::tempdir().unwrap();
    let record = dir.path().join("r.mcap");
    for idle in ["nan", "inf", "1e30", "-1", "0"] {
        let out = skater(&[
            "listen".as_ref(),
            "127.0.0.1:0".as_ref(),
            "--record".as_ref(),
            record.as_os_str(),
            "--idle".as_ref(),
            idle.as_ref(),
        ]);
        no_crash(&out, idle);
        assert_eq!(out.status.code(), Some(2), "{idle}: {}", stderr(&out));
        assert!(!record.exists(), "{idle}");
    }
    let busy = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = busy.local_addr().unwrap().to_string();
    let out = skater(&[
        "listen".as_ref(),
        addr.as_ref(),
        "--record".as_ref(),
        record.as_os_str(),
        "--idle".as_ref(),
        "1".as_ref(),
    ]);
    no_crash(&out, "busy port");
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(!record.exists(), "the record file was left behind");
}

/// The byte offsets of the top-level records of an MCAP file: (opcode, start, body length).
fn records(bytes: &[u8]) -> Vec<(u8, usize, usize)> {
    let mut out = Vec::new();
    let mut pos = 8;
    while pos + 9 <= bytes.len() {
        let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().unwrap()) as usize;
        out.push((bytes[pos], pos, len));
        if bytes[pos] == 0x02 {
            break;
        }
        pos += 9 + len;
    }
    out
}

/// Applies one damage recipe of `mcap-damage.json` to the bundled session's bytes.
fn damage(bytes: &[u8], c: &Value) -> Vec<u8> {
    let mut out = bytes.to_vec();
    if let Some(fraction) = c["truncate"].as_f64() {
        let keep = if fraction > 0.0 {
            (bytes.len() as f64 * fraction) as usize
        } else {
            (bytes.len() as f64 + fraction) as usize
        };
        out.truncate(keep);
        return out;
    }
    let all = records(bytes);
    let (_, start, len) = match (c["chunk"].as_u64(), c["record"].as_u64()) {
        (Some(k), _) => *all.iter().filter(|r| r.0 == 0x06).nth(k as usize).unwrap(),
        (_, Some(k)) => all[k as usize],
        _ => unreachable!(),
    };
    let offset = c["offset"].as_i64().unwrap();
    let at = match c["at"].as_str().unwrap() {
        "record" => start as i64 + offset,
        "body" => start as i64 + 9 + offset,
        "data" => {
            let body = start + 9;
            let compression =
                u32::from_le_bytes(bytes[body + 28..body + 32].try_into().unwrap()) as usize;
            let data = body + 32 + compression + 8;
            if offset >= 0 {
                data as i64 + offset
            } else {
                (start + 9 + len) as i64 + offset
            }
        }
        _ => unreachable!(),
    } as usize;
    if let Some(x) = c["xor"].as_u64() {
        out[at] ^= x as u8;
    }
    if let Some(x) = c["set_u8"].as_u64() {
        out[at] = x as u8;
    }
    if let Some(x) = c["set_u64"].as_u64() {
        out[at..at + 8].copy_from_slice(&x.to_le_bytes());
    }
    if let Some(d) = c["add"].as_i64() {
        let v = u64::from_le_bytes(out[at..at + 8].try_into().unwrap());
        out[at..at + 8].copy_from_slice(&v.wrapping_add_signed(d).to_le_bytes());
    }
    out
}

fn samples(rec: &skater::recording::Recording) -> usize {
    rec.streams().map(|(_, t)| t.times().len()).sum()
}

#[test]
fn damaged_recordings_keep_their_intact_records_and_never_crash() {
    let bytes = std::fs::read(sample()).unwrap();
    let (whole, _) = skater::recording::store::load(&sample()).unwrap();
    let total = samples(&whole);
    let cases: Value =
        serde_json::from_str(&std::fs::read_to_string(case("mcap-damage.json")).unwrap()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for c in cases["cases"].as_array().unwrap() {
        let name = c["name"].as_str().unwrap();
        let path = dir.path().join("damaged.mcap");
        std::fs::write(&path, damage(&bytes, c)).unwrap();
        for command in ["info", "export"] {
            let mut args = vec![command.as_ref(), path.as_os_str()];
            let csv = dir.path().join("csv");
            if command == "export" {
                args.extend(["--csv".as_ref(), csv.as_os_str()]);
            }
            let out = skater(&args);
            no_crash(&out, &format!("{name}: {command}"));
            if !out.status.success() {
                refused(&out, &format!("{name}: {command}"));
            }
            let _ = std::fs::remove_dir_all(&csv);
        }
        let loaded = skater::recording::store::load(&path);
        if c["keeps"].as_bool().unwrap() {
            let (rec, warnings) = loaded.unwrap_or_else(|e| panic!("{name}: {e}"));
            let kept = samples(&rec);
            assert!(kept > 0 && kept <= total, "{name}: kept {kept} of {total}");
            if c["at"] == "data" {
                assert!(kept < total, "{name}: a damaged chunk was read as intact");
            }
            assert!(!warnings.is_empty(), "{name}: damage without a warning");
            // What was kept is what was there.
            for (id, track) in rec.streams() {
                let original = whole.rows(id).unwrap();
                let rows = rec.rows(id).unwrap();
                for row in rows.iter().take(50) {
                    assert!(
                        original.contains(row),
                        "{name}: {id:?} {row:?} was not in the file"
                    );
                }
                let _ = track;
            }
        }
        // A window read through the index never crashes either.
        if let Ok(mut file) = skater::recording::store::RecordingFile::open(&path) {
            let _ = file.read_window(2.0, 6.0);
        }
    }
}

#[test]
fn a_plan_attachment_for_a_straight_that_is_not_there_is_kept_as_an_attachment() {
    let dir = tempfile::tempdir().unwrap();
    let (mut rec, _) = skater::recording::store::load(&sample()).unwrap();
    let plans = rec.plans.len();
    let json = rec.plans.first().map(|p| p.to_json()).unwrap_or_else(|| {
        std::fs::read_to_string(repo_file("assets/steady-straight.json")).unwrap()
    });
    rec.attachments.insert(
        "stroke-plan-99999999999.json".into(),
        json.clone().into_bytes(),
    );
    rec.attachments
        .insert(format!("stroke-plan-{}.json", plans + 7), json.into_bytes());
    let path = dir.path().join("s.mcap");
    skater::recording::store::save(&rec, &path).unwrap();
    let (back, warnings) = skater::recording::store::load(&path).unwrap();
    assert_eq!(back.plans.len(), plans);
    assert!(
        back.attachments
            .contains_key("stroke-plan-99999999999.json")
    );
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    let out = skater(&["info".as_ref(), path.as_os_str()]);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn a_straight_that_ends_before_it_starts_is_skipped_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let (mut rec, _) = skater::recording::store::load(&sample()).unwrap();
    rec.events
        .push(skater::recording::Event::Straight { t: 6.0, t1: 3.0 });
    let path = dir.path().join("s.mcap");
    skater::recording::store::save(&rec, &path).unwrap();
    let (back, warnings) = skater::recording::store::load(&path).unwrap();
    assert!(
        warnings.iter().any(|w| w.contains("ends at 3")),
        "{warnings:?}"
    );
    assert!(
        !back
            .events
            .contains(&skater::recording::Event::Straight { t: 6.0, t1: 3.0 })
    );
    for args in [
        vec!["info".as_ref(), path.as_os_str()],
        vec![
            "render".as_ref(),
            path.as_os_str(),
            "--time".as_ref(),
            "4".as_ref(),
            "--size".as_ref(),
            "64x36".as_ref(),
            "--out".as_ref(),
            dir.path().join("f.png").as_os_str(),
        ],
    ] {
        let out = skater(&args);
        no_crash(&out, "reversed straight");
        assert!(out.status.success(), "{}", stderr(&out));
    }
}

#[test]
fn huge_stored_times_do_not_stall_the_writer() {
    // The track-cloud loop once stopped advancing where t + 10 s == t.
    let dir = tempfile::tempdir().unwrap();
    let mut rec = skater::recording::Recording::default();
    let body = rec.stream_mut(skater::recording::StreamId::Igps(
        skater::recording::Location::Body,
    ));
    for (t, y) in [(0.0, 0.0), (0.033, 0.3), (1.7e10, 0.6)] {
        body.push_row(t, [0.0, y, 1.0]);
    }
    let path = dir.path().join("s.mcap");
    skater::recording::store::save(&rec, &path).unwrap();
    let (back, _) = skater::recording::store::load(&path).unwrap();
    assert_eq!(back.igps[&skater::recording::Location::Body].t.len(), 3);
}

#[cfg(feature = "rerun")]
#[test]
fn a_record_file_that_cannot_be_created_is_an_output_failure() {
    // A folder that is a file: the record cannot be created (exit 1, as for any output).
    let dir = tempfile::tempdir().unwrap();
    let not_a_folder = dir.path().join("file");
    std::fs::write(&not_a_folder, "x").unwrap();
    let record = not_a_folder.join("r.mcap");
    let out = skater(&[
        "listen".as_ref(),
        "127.0.0.1:0".as_ref(),
        "--record".as_ref(),
        record.as_os_str(),
        "--idle".as_ref(),
        "1".as_ref(),
    ]);
    no_crash(&out, "record in a file");
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert_eq!(
        stderr(&out).trim_end().lines().count(),
        1,
        "{}",
        stderr(&out)
    );
}

#[test]
fn frame_ranges_that_overflow_and_oversized_plans_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    for frames in ["0:1e308:1", "0:10:1e-300", "0:inf:1", "nan:1:0.1"] {
        let out = skater(&[
            "render".as_ref(),
            sample().as_os_str(),
            "--frames".as_ref(),
            frames.as_ref(),
            "--out".as_ref(),
            dir.path().join("frames").as_os_str(),
        ]);
        refused(&out, frames);
    }
    // A plan larger than the limit is refused before it is read (a sparse file: no disk).
    let plan = dir.path().join("huge.json");
    std::fs::File::create(&plan)
        .unwrap()
        .set_len(65 << 20)
        .unwrap();
    let out = skater(&[
        "simulate".as_ref(),
        plan.as_os_str(),
        "--out".as_ref(),
        dir.path().join("run.csv").as_os_str(),
    ]);
    assert!(refused(&out, "huge plan").contains("larger than the limit"));
}

#[test]
fn c3d_files_that_made_the_reader_loop_or_allocate_without_bound_are_refused() {
    // Found by the fuzz target: a parameter name of -128 characters and a damaged parameter
    // type sent c3dio's parameter walk round for ever; a last frame before the first made it
    // size its grid at 65 536 frames (102 GB). Each must be refused at once, in one line.
    let dir = tempfile::tempdir().unwrap();
    for k in [86912, 194896, 247088] {
        let (out, written) = import(dir.path(), "--c3d", &case(&format!("c3d-case-{k}.c3d")));
        let err = refused(&out, &format!("c3d case {k}"));
        assert!(err.contains("damaged C3D file"), "{err}");
        assert!(!written.exists());
    }
}

#[test]
fn two_saves_of_one_recording_run_one_after_the_other_and_leave_no_temporary() {
    let dir = tempfile::tempdir().unwrap();
    let s = sample_copy(dir.path());
    // A temporary that a killed run left ten minutes ago, and one a live writer holds.
    let stale = dir.path().join(".skater-killed.tmp");
    std::fs::write(&stale, b"half a recording").unwrap();
    let old = std::time::SystemTime::now() - std::time::Duration::from_secs(600);
    std::fs::File::options()
        .write(true)
        .open(&stale)
        .unwrap()
        .set_modified(old)
        .unwrap();
    let live = dir.path().join(".skater-live.tmp");
    let held = std::fs::File::create(&live).unwrap();
    held.set_modified(old).unwrap();
    held.lock().unwrap();
    let bin = env!("CARGO_BIN_EXE_skater");
    let runs: Vec<_> = ["1", "2"]
        .into_iter()
        .map(|k| {
            std::process::Command::new(bin)
                .args([
                    "fit",
                    &s,
                    "--straight",
                    k,
                    "--input-replicates",
                    "0",
                    "--save",
                ])
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for run in runs {
        let out = run.wait_with_output().unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
    }
    let (rec, warnings) = skater::recording::store::load(Path::new(&s)).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    let fit = skater::fit::FitReport::saved(&rec).expect("a fit is saved");
    assert_eq!(fit.segments.len(), 1);
    assert!(!stale.exists(), "the killed run's temporary is removed");
    assert!(live.exists(), "a temporary whose writer lives is kept");
    drop(held);
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[cfg(not(feature = "rerun"))]
#[test]
fn a_build_without_rerun_says_how_to_get_its_commands() {
    for args in [
        vec!["rerun", "x.mcap", "--save", "x.rrd"],
        vec!["listen", "--record", "x.mcap"],
    ] {
        let out = skater(&args);
        let err = refused(&out, args[0]);
        assert!(err.contains("--features rerun"), "{err}");
    }
}
