//! The Python package on a real interpreter: a virtual environment made here (`python3 -m
//! venv`), maturin, pytest, pyarrow, polars, pandas, numpy and mypy, and scipy, matplotlib and
//! ray for the examples of `examples/python/`, installed into it from the package index, the
//! wheel of `python/` built by maturin in this target folder and the release profile, and
//! installed, then `python/tests` run by pytest with a timeout. The wheel is built
//! with the `workspace-build` feature, which gives its dependencies the workspace's features, so
//! that a build after `cargo test --workspace` reuses what that built and compiles only pyo3,
//! numpy, pyo3-arrow and the extension. A step that cannot be done fails the test (it is never
//! skipped): a Python without `venv`, a package index that cannot be reached, a wheel that does
//! not build, and pytest's "no tests ran" (exit code 5) are failures.

use crate::util;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// What pytest may take, s (the suite takes about a minute; the paper run's comparison most).
const PYTEST_TIMEOUT: Duration = Duration::from_secs(20 * 60);
/// What building the wheel may take, s (a cold build compiles pyo3, arrow and cohort again).
const BUILD_TIMEOUT: Duration = Duration::from_secs(40 * 60);

/// The packages the tests use (maturin builds the wheel; scipy, matplotlib and ray are the
/// examples', and `ray` alone, without `[default]`, has the `ray start` that test_ray.py runs;
/// pettingzoo and gymnasium are `cohort.envs`').
const PACKAGES: [&str; 12] = [
    "maturin>=1.9.4,<2",
    "pytest",
    "pyarrow",
    "polars",
    "pandas",
    "numpy",
    "mypy",
    "scipy",
    "matplotlib",
    "ray",
    "pettingzoo>=1.24",
    "gymnasium>=1.0",
];

/// The target folder this test binary was built in (`<target>/release/deps/suite-...`).
fn target_dir() -> PathBuf {
    let exe = PathBuf::from(env!("CARGO_BIN_EXE_cohort"));
    exe.parent().and_then(Path::parent).map(Path::to_path_buf).expect("the program lies in <target>/release")
}

/// Runs a command to its end within `timeout`, its output inherited (so that a CI log shows
/// it); its exit code, or why it has none.
fn run(what: &str, cmd: &mut Command, timeout: Duration) -> Result<i32, String> {
    let started = Instant::now();
    let mut child = cmd.stdin(Stdio::null()).spawn().map_err(|e| format!("{what}: cannot start: {e}"))?;
    loop {
        if let Some(status) = child.try_wait().map_err(|e| format!("{what}: {e}"))? {
            return status.code().ok_or_else(|| format!("{what}: ended by a signal ({status})"));
        }
        if started.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("{what}: still running after {} s, stopped", timeout.as_secs()));
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn must(what: &str, cmd: &mut Command, timeout: Duration) {
    match run(what, cmd, timeout) {
        Ok(0) => {}
        Ok(code) => panic!("{what} failed with exit code {code}"),
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn the_python_package_builds_installs_and_passes_its_tests() {
    let root = util::root();
    let target = target_dir();
    let venv = target.join("python-venv");
    let python = venv.join("bin/python");
    if !python.is_file() {
        must(
            "python3 -m venv (on Debian: apt-get install python3-venv)",
            Command::new("python3").arg("-m").arg("venv").arg(&venv),
            Duration::from_secs(300),
        );
    }
    must(
        "pip install of the test's packages from the package index",
        Command::new(&python).args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check"]).args(PACKAGES),
        Duration::from_secs(20 * 60),
    );

    let wheels = target.join("python-wheels");
    let _ = std::fs::remove_dir_all(&wheels);
    let started = Instant::now();
    must(
        "maturin build --release",
        Command::new(venv.join("bin/maturin"))
            // the workspace's features, so that what `cargo test --workspace` built is reused
            .args(["build", "--release", "--quiet", "--features", "workspace-build", "--manifest-path"])
            .arg(root.join("python/Cargo.toml"))
            .arg("--out")
            .arg(&wheels)
            .arg("--interpreter")
            .arg(&python)
            .env("CARGO_TARGET_DIR", &target),
        BUILD_TIMEOUT,
    );
    let built = started.elapsed();
    println!("the wheel built in {:.1} s", built.as_secs_f64());
    eprintln!("the wheel built in {:.1} s", built.as_secs_f64());
    let wheel = std::fs::read_dir(&wheels)
        .expect("maturin's output folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|x| x == "whl"))
        .expect("a wheel in maturin's output folder");
    let name = wheel.file_name().unwrap().to_string_lossy().into_owned();
    assert!(name.starts_with("cohort_sim-") && name.contains("-cp310-abi3-"), "{name}");
    must(
        "pip install of the wheel",
        Command::new(&python)
            .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--force-reinstall", "--no-deps"])
            .arg(&wheel),
        Duration::from_secs(300),
    );

    let code = run(
        "pytest python/tests",
        Command::new(&python)
            .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
            .arg(root.join("python/tests"))
            .current_dir(&root)
            .env("COHORT_BIN", env!("CARGO_BIN_EXE_cohort"))
            .env("CARGO_TARGET_DIR", &target),
        PYTEST_TIMEOUT,
    );
    match code {
        Ok(0) => {}
        Ok(5) => panic!("pytest ran no tests (exit code 5)"),
        Ok(c) => panic!("pytest failed with exit code {c}"),
        Err(e) => panic!("{e}"),
    }
}
