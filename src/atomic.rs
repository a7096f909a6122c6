//! Atomic file writes: nothing already recorded is ever lost or left half-written. Content goes to a
//! temporary file beside the target, is flushed to disk, then renamed over the target; the folder is
//! synced so the rename survives a power cut. A new file gets mode 0644 (an existing one keeps its mode).

use std::io::{BufWriter, Write};
use std::path::Path;

/// Write through `fill` into a temporary file beside `path`, then rename it over `path`. `io_err` turns
/// an I/O failure (with what was being done) into the caller's error type. The temporary file is
/// removed on any error, and `path` is untouched.
pub fn write_with<E>(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> Result<(), E>,
    io_err: impl Fn(&'static str, std::io::Error) -> E,
) -> Result<(), E> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| io_err("cannot create a temporary file beside it", e))?;
    {
        let mut w = BufWriter::with_capacity(1 << 16, tmp.as_file());
        fill(&mut w)?;
        w.flush().map_err(|e| io_err("cannot write a temporary file", e))?;
    }
    tmp.as_file()
        .sync_all()
        .map_err(|e| io_err("cannot flush a temporary file to disk", e))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(path)
            .map(|m| m.permissions().mode() & 0o7777)
            .unwrap_or(0o644);
        std::fs::set_permissions(tmp.path(), std::fs::Permissions::from_mode(mode))
            .map_err(|e| io_err("cannot set the permissions of a temporary file", e))?;
    }
    tmp.persist(path)
        .map_err(|e| io_err("cannot rename the temporary file over it", e.error))?;
    #[cfg(unix)]
    if let Ok(d) = std::fs::File::open(dir) {
        // makes the rename durable; failing here cannot lose data already renamed
        let _ = d.sync_all();
    }
    Ok(())
}

/// Write `bytes` to `path` atomically.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_with(path, |w| w.write_all(bytes), |_, e| e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_whole_and_keeps_the_old_file_on_failure() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_bytes(&p, b"first").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"first");
        let r: Result<(), String> = write_with(
            &p,
            |w| {
                w.write_all(b"half").map_err(|e| e.to_string())?;
                Err("failed midway".into())
            },
            |a, e| format!("{a}: {e}"),
        );
        assert!(r.is_err());
        assert_eq!(std::fs::read(&p).unwrap(), b"first");
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            1,
            "no temporary file left behind"
        );
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            assert_eq!(std::fs::metadata(&p).unwrap().permissions().mode() & 0o777, 0o644);
        }
    }
}
