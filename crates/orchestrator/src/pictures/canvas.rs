//! The base every picture is drawn on: the embedded font, one way to report a drawing error,
//! and [`png`], which writes a picture atomically through [`crate::fsio`] (the encoder writes a
//! temporary file beside the final name, which is renamed onto it once complete).

use std::path::Path;
use std::sync::Once;

use plotters::style::FontStyle;

/// The font every picture uses (DejaVu Sans, licence in `assets/DejaVuSans-LICENSE.txt`),
/// embedded so that pictures render the same on hosts without fonts.
static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Registers the embedded DejaVu Sans as plotters' "sans-serif" family, once per process.
/// plotters' `ab_glyph` backend draws no text until a font is registered.
pub fn ensure_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is a fixed, valid TTF compiled into the binary; a failure here is a
        // packaging bug, reported once on stderr rather than panicking in a report.
        if plotters::style::register_font("sans-serif", FontStyle::Normal, DEJAVU_SANS).is_err() {
            eprintln!("sphmc: could not register the embedded DejaVu Sans font");
        }
    });
}

/// A plotters error while drawing `path`, as one line.
pub(crate) fn draw_err<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> String + '_ {
    move |e| format!("{}: drawing failed: {e}", path.display())
}

/// The bitmap backend reports a missing folder only when the picture is saved, as a debug
/// string; say it plainly first.
pub(crate) fn check_parent(path: &Path) -> Result<(), String> {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() && !d.is_dir() => Err(format!(
            "{}: the folder {} does not exist",
            path.display(),
            d.display()
        )),
        _ => Ok(()),
    }
}

/// Draw a PNG at `path` atomically: `draw` gets the temporary path to hand to the encoder
/// (it keeps the `.png` extension, by which the encoder picks the format) and reports its
/// errors against `path`.
pub(crate) fn png(
    path: &Path,
    draw: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), String> {
    check_parent(path)?;
    // The image encoder reports a folder it cannot write as a nested debug string: find out
    // first, and say it in a line.
    let probe = crate::fsio::temp_path(path);
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .and_then(|_| std::fs::remove_file(&probe))
        .map_err(|e| {
            let folder = path.parent().filter(|d| !d.as_os_str().is_empty());
            format!(
                "cannot write {}: the folder {} does not take new files ({e})",
                path.display(),
                folder.map_or(".".into(), |d| d.display().to_string())
            )
        })?;
    crate::fsio::produce_atomically(path, draw).map_err(|e| match e {
        crate::fsio::WriteError::Content(message) => message,
        other => other.describe(path),
    })
}
