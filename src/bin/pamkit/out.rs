//! Printing that never panics: a closed pipe (`pamkit check ... | head`) ends the output quietly.

use std::io::Write;

/// Print `text` to standard output; if the reader has gone away, stop printing and exit quietly.
pub fn print(text: &str) {
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
    }
}

/// [`print`] with a newline.
pub fn println(text: &str) {
    print(&format!("{text}\n"));
}
