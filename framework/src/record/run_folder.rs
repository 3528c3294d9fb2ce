//! A run's output folder: never a mix of two runs' files.
//!
//! Running a spec again into its folder replaces that run: cohort's files from before
//! (time histories, summary, recording, figures) are removed first, so that no figure or
//! recording of the old run is left beside the new CSVs. A folder that holds another spec's run
//! is refused unless `--force`; files that cohort does not write are never touched.

use std::path::{Path, PathBuf};

/// A run folder that cannot be prepared.
#[derive(Debug, thiserror::Error)]
pub enum RunFolderError {
    /// The path is a file.
    #[error("{} is a file, not a folder; choose another `--out`", .0.display())]
    NotAFolder(PathBuf),
    /// The folder holds another spec's run (or files of a run of unknown spec).
    #[error("{} holds {whose}; choose another folder with `--out`, or pass `--force` to replace its files", out.display())]
    HoldsAnother {
        /// The folder.
        out: PathBuf,
        /// Whose run it holds, in words.
        whose: String,
    },
    /// A file or folder could not be removed or created.
    #[error("cannot {what} {}: {source}", path.display())]
    Io {
        /// `remove` or `create`.
        what: &'static str,
        /// The file or folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// The files and folders a run writes.
const RUN_FILES: [&str; 6] =
    ["agents.csv", "edges.csv", "agents.parquet", "edges.parquet", "summary.json", "recording.rrd"];
const RUN_FOLDERS: [&str; 1] = ["figures"];

/// A prepared output folder.
pub struct RunFolder;

impl RunFolder {
    /// Creates `out`, or clears cohort's files from it when it holds a run of the same spec
    /// (or of another spec, with `force`).
    pub fn prepare(out: &Path, spec: &Path, force: bool) -> Result<(), RunFolderError> {
        let io = |what: &'static str, path: &Path, source: std::io::Error| RunFolderError::Io {
            what,
            path: path.to_path_buf(),
            source,
        };
        if out.exists() && !out.is_dir() {
            return Err(RunFolderError::NotAFolder(out.to_path_buf()));
        }
        if out.is_dir() {
            let held: Vec<PathBuf> =
                RUN_FILES.iter().chain(&RUN_FOLDERS).map(|f| out.join(f)).filter(|p| p.exists()).collect();
            if !held.is_empty() {
                let previous = previous_spec(out);
                let same = previous.as_deref().is_some_and(|p| same_file(p, spec));
                if !same && !force {
                    let whose = match &previous {
                        Some(p) => format!("a run of {}", p.display()),
                        None => "another run's files".to_string(),
                    };
                    return Err(RunFolderError::HoldsAnother { out: out.to_path_buf(), whose });
                }
                for path in held {
                    let removed =
                        if path.is_dir() { std::fs::remove_dir_all(&path) } else { std::fs::remove_file(&path) };
                    removed.map_err(|e| io("remove", &path, e))?;
                }
            }
        }
        std::fs::create_dir_all(out).map_err(|e| io("create", out, e))
    }
}

/// The spec named in the folder's `summary.json` (its absolute path, `spec_file`), if any.
fn previous_spec(out: &Path) -> Option<PathBuf> {
    let text = std::fs::read_to_string(out.join("summary.json")).ok()?;
    let json: serde_json::Value = serde_json::from_str(&text).ok()?;
    json.get("spec_file").or_else(|| json.get("spec"))?.as_str().map(PathBuf::from)
}

/// Whether two paths name one file (compared as written when either cannot be resolved).
fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}
