//! Output files written all-or-nothing: each goes to a temporary name next to its final path
//! and is renamed into place only when every output has been written.

use std::path::{Path, PathBuf};

use crate::CliResult;

/// Outputs staged under temporary names until [`Staging::commit`].
#[derive(Default)]
pub struct Staging {
    /// `(temporary, final)` paths of the staged files.
    files: Vec<(PathBuf, PathBuf)>,
    /// Directories this run created (removed again if it does not commit).
    created_dirs: Vec<PathBuf>,
    committed: bool,
}

impl Staging {
    /// Stages `bytes` for `path`; its directory is created if missing.
    pub fn write(&mut self, path: &Path, bytes: &[u8]) -> CliResult<()> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        self.create_dir(&dir)?;
        let name = path
            .file_name()
            .ok_or_else(|| format!("{} is not a file path", path.display()))?;
        let temporary = dir.join(format!(
            ".{}.partial-{}",
            name.to_string_lossy(),
            std::process::id()
        ));
        std::fs::write(&temporary, bytes)
            .map_err(|e| format!("cannot write {}: {e}", temporary.display()))?;
        self.files.push((temporary, path.to_path_buf()));
        Ok(())
    }

    /// Creates `dir` and its missing ancestors, remembering which ones were new.
    fn create_dir(&mut self, dir: &Path) -> CliResult<()> {
        let missing: Vec<PathBuf> = dir
            .ancestors()
            .take_while(|d| !d.as_os_str().is_empty() && !d.exists())
            .map(Path::to_path_buf)
            .collect();
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create directory {}: {e}", dir.display()))?;
        self.created_dirs.extend(missing.into_iter().rev());
        Ok(())
    }

    /// Renames every staged file to its final path.
    pub fn commit(mut self) -> CliResult<()> {
        for (temporary, path) in &self.files {
            std::fs::rename(temporary, path)
                .map_err(|e| format!("cannot move output into {}: {e}", path.display()))?;
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staging {
    /// Without a commit, removes the temporary files and the directories made for them.
    fn drop(&mut self) {
        if self.committed {
            return;
        }
        for (temporary, _) in &self.files {
            let _ = std::fs::remove_file(temporary);
        }
        for dir in self.created_dirs.iter().rev() {
            let _ = std::fs::remove_dir(dir);
        }
    }
}
