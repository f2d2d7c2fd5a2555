//! Writing files so that nothing already written is lost.

/// Write a file whole: to a temporary name beside it first, then renamed over it, so a reader
/// never sees half a file and a run killed while writing leaves the previous version.
pub fn write_whole(path: &std::path::Path, text: &str) -> std::io::Result<()> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text)?;
    std::fs::rename(&tmp, path)
}
