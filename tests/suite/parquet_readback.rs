//! `runs.parquet` of a sweep, and `agents.parquet` and `edges.parquet` of a run, read back in
//! pandas and polars with the values and types of their CSV files.
//! Skipped, with a message, where python3 with pandas, pyarrow and polars is not installed
//! (`.ci/run` installs them).

use crate::util;

use std::process::Command;

const CHECK: &str = r#"
import sys, math
import pandas as pd, polars as pl
d = sys.argv[1]
csv = pd.read_csv(d + "/runs.csv", keep_default_na=False, na_values=[""])
pq = pd.read_parquet(d + "/runs.parquet")
pol = pl.read_parquet(d + "/runs.parquet")
assert list(pq.columns) == list(csv.columns) == pol.columns, (list(pq.columns), list(csv.columns))
assert len(pq) == len(csv) == pol.height == 4
assert str(pq["index"].dtype) == "int64" and str(pq["seed"].dtype) == "int64"
assert pol.schema["formation_settle_0.05"] == pl.Float64 and pol.schema["status"] == pl.String and pol.schema["topology.inactive_edges"] == pl.String
for c in csv.columns:
    for a, b, p in zip(csv[c], pq[c], pol[c].to_list()):
        if isinstance(a, float) and math.isnan(a):
            assert b is None or (isinstance(b, float) and math.isnan(b)), (c, a, b)
            assert p is None, (c, p)
        else:
            assert a == b == p, (c, a, b, p)
print("ok", len(csv.columns), "columns")
"#;

#[test]
fn pandas_and_polars_read_the_parquet_table_as_the_csv() {
    let have = Command::new("python3").args(["-c", "import pandas, pyarrow, polars"]).output();
    if !have.is_ok_and(|o| o.status.success()) {
        println!("SKIPPED parquet read-back: python3 with pandas, pyarrow and polars is not installed");
        return;
    }
    let dir = std::env::temp_dir().join(format!("cohort-parquet-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let base = util::root().join("specs/paper_section5.ron");
    let sweep = dir.join("sweep.ron");
    // the second run diverges: its settle times are null, its message is text
    std::fs::write(
        &sweep,
        format!(
            "(base: {:?}, set: {{\"time.duration\": 1.0, \"time.sample_period\": 0.25}},\n vary: [Grid({{\"time.step\": [0.001, 0.25], \"topology.inactive_edges\": [Run]}}), Zip({{\"agents[uav2].initial.position\": [(3.0, 2.0, 6.0), (3.5, 2.0, 6.0)]}})])\n",
            base.display().to_string()
        ),
    )
    .unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_cohort"))
        .arg("sweep")
        .arg(&sweep)
        .arg("--out")
        .arg(dir.join("out"))
        .arg("-q")
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let check = Command::new("python3").args(["-c", CHECK]).arg(dir.join("out")).output().unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&check.stdout), String::from_utf8_lossy(&check.stderr));
    assert!(check.status.success() && text.starts_with("ok"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

const RUN_CHECK: &str = r#"
import sys, math
import pandas as pd, polars as pl
d = sys.argv[1]
for table, n in [("agents", 101 * 5), ("edges", 101 * 13)]:
    csv = pd.read_csv(f"{d}/csv/{table}.csv", keep_default_na=False, na_values=[""])
    pq = pd.read_parquet(f"{d}/parquet/{table}.parquet")
    pol = pl.read_parquet(f"{d}/parquet/{table}.parquet")
    assert list(pq.columns) == list(csv.columns) == pol.columns, (table, list(pq.columns))
    assert len(pq) == len(csv) == pol.height == n, (table, len(pq), len(csv))
    assert pol.schema["t"] == pl.Float64 and pol.schema["agent"] == pl.String
    if table == "edges":
        assert pol.schema["active"] == pl.Boolean
    for c in csv.columns:
        for a, b, p in zip(csv[c], pq[c], pol[c].to_list()):
            if isinstance(a, float) and math.isnan(a):
                assert p is None and (b is None or math.isnan(b)), (table, c, a, b, p)
            elif c == "active":
                assert bool(a) == b == p, (table, c, a, b, p)
            else:
                assert a == b == p, (table, c, a, b, p)
print("ok")
"#;

#[test]
fn pandas_and_polars_read_a_parquet_run_as_its_csv_files() {
    let have = Command::new("python3").args(["-c", "import pandas, pyarrow, polars"]).output();
    if !have.is_ok_and(|o| o.status.success()) {
        println!("SKIPPED parquet run read-back: python3 with pandas, pyarrow and polars is not installed");
        return;
    }
    let dir = std::env::temp_dir().join(format!("cohort-parquet-run-readback-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("paper_1s.ron");
    std::fs::write(&spec, util::paper_variant(&[("duration: 20.0", "duration: 1.0")])).unwrap();
    for format in ["csv", "parquet"] {
        let run = Command::new(env!("CARGO_BIN_EXE_cohort"))
            .args(["run", spec.to_str().unwrap(), "--no-figures", "-q", "--format", format, "--out"])
            .arg(dir.join(format))
            .output()
            .unwrap();
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    }
    let check = Command::new("python3").args(["-c", RUN_CHECK]).arg(&dir).output().unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&check.stdout), String::from_utf8_lossy(&check.stderr));
    assert!(check.status.success() && text.starts_with("ok"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}
