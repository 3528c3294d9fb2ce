//! The Slurm example on a real one-node cluster: munge, slurmctld and slurmd started here on
//! localhost, `examples/slurm/sweep.sbatch` submitted as a 4-task array, the shards merged and
//! compared with the same sweep run locally. Skipped, with a message saying why, where Slurm
//! cannot be started (not root, `slurm-wlm` or `munge` not installed, a daemon that does not
//! come up); `.ci/run` installs both.

use crate::util;

use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Daemons this test started, stopped by their process ids when it ends.
struct Daemons(Vec<(&'static str, Child)>);

impl Drop for Daemons {
    fn drop(&mut self) {
        for (_, child) in self.0.iter_mut().rev() {
            unsafe {
                libc::kill(child.id() as i32, libc::SIGTERM);
            }
            let deadline = Instant::now() + Duration::from_secs(10);
            while Instant::now() < deadline {
                if let Ok(Some(_)) = child.try_wait() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(100));
            }
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

fn which(program: &str) -> Option<PathBuf> {
    std::env::var_os("PATH")?
        .to_str()?
        .split(':')
        .chain(["/usr/sbin", "/sbin"])
        .map(|d| Path::new(d).join(program))
        .find(|p| p.is_file())
}

fn output(cmd: &mut Command) -> Option<String> {
    let out = cmd.output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn skip(why: &str) {
    println!("SKIPPED slurm test: {why}");
    eprintln!("SKIPPED slurm test: {why}");
}

/// Starts munged (as user munge, with a key made here if there is none) and a one-node
/// cluster configured in `dir`; returns the daemons and the slurm.conf path, or why not.
fn start_cluster(dir: &Path) -> Result<(Daemons, PathBuf), String> {
    if unsafe { libc::geteuid() } != 0 {
        return Err("the daemons need root".into());
    }
    let bins: Vec<PathBuf> = ["munged", "slurmctld", "slurmd", "sbatch", "sinfo"]
        .iter()
        .map(|b| which(b).ok_or_else(|| format!("`{b}` is not installed (apt-get install -y slurm-wlm munge)")))
        .collect::<Result<_, _>>()?;
    let (munged, slurmctld, slurmd) = (&bins[0], &bins[1], &bins[2]);
    let uid: u32 =
        output(Command::new("id").args(["-u", "munge"])).and_then(|s| s.parse().ok()).ok_or("no user munge")?;
    let gid: u32 =
        output(Command::new("id").args(["-g", "munge"])).and_then(|s| s.parse().ok()).ok_or("no group munge")?;
    let mut daemons = Daemons(Vec::new());
    let key = Path::new("/etc/munge/munge.key");
    let socket = Path::new("/run/munge/munge.socket.2");
    if !socket.exists() {
        std::fs::create_dir_all("/etc/munge").map_err(|e| e.to_string())?;
        std::fs::create_dir_all("/run/munge").map_err(|e| e.to_string())?;
        for d in ["/run/munge", "/var/lib/munge", "/var/log/munge", "/etc/munge"] {
            let _ = std::fs::create_dir_all(d);
            let _ = Command::new("chown").args(["munge:munge", d]).status();
        }
        if !key.exists() {
            let mut key_bytes = vec![0u8; 1024];
            let mut f = std::fs::File::open("/dev/urandom").map_err(|e| e.to_string())?;
            std::io::Read::read_exact(&mut f, &mut key_bytes).map_err(|e| e.to_string())?;
            std::fs::write(key, &key_bytes).map_err(|e| e.to_string())?;
            let _ = Command::new("chown").args(["munge:munge", "/etc/munge/munge.key"]).status();
            let _ = Command::new("chmod").args(["400", "/etc/munge/munge.key"]).status();
        }
        let child = Command::new(munged)
            .arg("--foreground")
            .uid(uid)
            .gid(gid)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| format!("munged does not start: {e}"))?;
        daemons.0.push(("munged", child));
        let deadline = Instant::now() + Duration::from_secs(10);
        while !socket.exists() {
            if Instant::now() > deadline {
                return Err("munged did not open its socket within 10 s".into());
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    }
    let host = output(Command::new("hostname").arg("-s")).ok_or("no host name")?;
    let cpus = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    let mem_mb: u64 = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|m| m.lines().next().and_then(|l| l.split_whitespace().nth(1)).and_then(|kb| kb.parse::<u64>().ok()))
        .map(|kb| kb / 1024 / 2)
        .unwrap_or(1000);
    for d in ["state", "spool", "log"] {
        std::fs::create_dir_all(dir.join(d)).map_err(|e| e.to_string())?;
    }
    let d = dir.display();
    let conf = format!(
        "ClusterName=cohorttest\nSlurmctldHost={host}\nSlurmUser=root\nSlurmdUser=root\nAuthType=auth/munge\n\
         SlurmctldPort=16817\nSlurmdPort=16818\nProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n\
         SelectType=select/cons_tres\nSelectTypeParameters=CR_CPU\nJobAcctGatherType=jobacct_gather/none\n\
         ReturnToService=2\nMpiDefault=none\nStateSaveLocation={d}/state\nSlurmdSpoolDir={d}/spool\n\
         SlurmctldPidFile={d}/slurmctld.pid\nSlurmdPidFile={d}/slurmd.pid\nSlurmctldLogFile={d}/log/slurmctld.log\n\
         SlurmdLogFile={d}/log/slurmd.log\nNodeName={host} CPUs={cpus} RealMemory={mem_mb} State=UNKNOWN\n\
         PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n"
    );
    let conf_path = dir.join("slurm.conf");
    std::fs::write(&conf_path, conf).map_err(|e| e.to_string())?;
    for (name, bin) in [("slurmctld", slurmctld), ("slurmd", slurmd)] {
        let child = Command::new(bin)
            .args(["-D", "-f"])
            .arg(&conf_path)
            .env("SLURM_CONF", &conf_path)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| format!("{name} does not start: {e}"))?;
        daemons.0.push((name, child));
        std::thread::sleep(Duration::from_millis(500));
    }
    let deadline = Instant::now() + Duration::from_secs(40);
    loop {
        let state = output(Command::new(&bins[4]).args(["-h", "-o", "%T"]).env("SLURM_CONF", &conf_path));
        if state.as_deref().is_some_and(|s| s.starts_with("idle") || s.starts_with("mixed")) {
            return Ok((daemons, conf_path));
        }
        for (name, child) in daemons.0.iter_mut() {
            if let Ok(Some(status)) = child.try_wait() {
                return Err(format!("{name} exited ({status}); see {d}/log"));
            }
        }
        if Instant::now() > deadline {
            return Err(format!("the node is not idle after 40 s (sinfo says {state:?}); see {d}/log"));
        }
        std::thread::sleep(Duration::from_millis(500));
    }
}

#[test]
fn the_sbatch_array_gives_the_table_of_a_local_sweep() {
    let dir = std::env::temp_dir().join(format!("cohort-slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (daemons, conf) = match start_cluster(&dir) {
        Ok(x) => x,
        Err(why) => return skip(&why),
    };
    let sweep = dir.join("sweep.ron");
    let base = util::root().join("specs/paper_section5.ron");
    std::fs::write(
        &sweep,
        format!(
            "(base: {:?}, seed: 3, set: {{\"time.duration\": 2.0}},\n vary: [Random(draws: 8, per: {{\"agents[*].initial.position\": Offset(Uniform(-0.5, 0.5))}})])\n",
            base.display().to_string()
        ),
    )
    .unwrap();
    let cohort = env!("CARGO_BIN_EXE_cohort");
    let out = Command::new("sbatch")
        .args(["--array=0-3", "--wait", "--chdir"])
        .arg(&dir)
        .arg(util::root().join("examples/slurm/sweep.sbatch"))
        .arg(&sweep)
        .arg(dir.join("cluster"))
        .env("SLURM_CONF", &conf)
        .env("COHORT", cohort)
        .output()
        .expect("sbatch runs");
    let logs = std::fs::read_dir(&dir)
        .map(|d| {
            d.flatten()
                .filter(|e| e.file_name().to_string_lossy().starts_with("slurm-"))
                .map(|e| std::fs::read_to_string(e.path()).unwrap_or_default())
                .collect::<String>()
        })
        .unwrap_or_default();
    assert!(
        out.status.success(),
        "sbatch: {}{}\n{logs}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    // array tasks 0-3 are shards 1 to 4 (shards count from 1)
    for k in 1..=4 {
        assert!(dir.join(format!("cluster/shard-{k}-of-4.csv")).exists(), "shard {k} of 4 is missing\n{logs}");
    }
    let merge = Command::new(cohort).args(["sweep", "merge"]).arg(dir.join("cluster")).output().unwrap();
    assert!(merge.status.success(), "{}", String::from_utf8_lossy(&merge.stderr));
    let local =
        Command::new(cohort).arg("sweep").arg(&sweep).arg("--out").arg(dir.join("local")).arg("-q").output().unwrap();
    assert!(local.status.success(), "{}", String::from_utf8_lossy(&local.stderr));
    let a = std::fs::read_to_string(dir.join("cluster/runs.csv")).unwrap();
    let b = std::fs::read_to_string(dir.join("local/runs.csv")).unwrap();
    assert_eq!(a.lines().count(), 9);
    assert_eq!(a, b, "the merged shards and the local sweep differ");
    // two equal tables of failed runs would be equal too: every run reached its 2 s
    let mut table = csv::Reader::from_reader(a.as_bytes());
    let header: Vec<String> = table.headers().unwrap().iter().map(String::from).collect();
    let column = |name: &str| header.iter().position(|h| h == name).unwrap_or_else(|| panic!("a `{name}` column"));
    let (status, t_end) = (column("status"), column("t_end"));
    let rows: Vec<csv::StringRecord> = table.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 8);
    for r in &rows {
        assert_eq!((&r[status], r[t_end].parse::<f64>().ok()), ("ok", Some(2.0)), "{r:?}");
    }
    drop(daemons);
    let _ = std::fs::remove_dir_all(&dir);
}
