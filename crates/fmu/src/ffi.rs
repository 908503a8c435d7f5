//! What both C interfaces share: reading the importer's pointers, and a
//! guard that turns a panic into an error status instead of unwinding into
//! C.
//!
//! Every `unsafe` in this crate is here or at a C entry point: the FMI
//! interfaces hand raw pointers and lengths, and reading them is the only
//! thing a C ABI can do. The functions below check what can be checked
//! (null pointers, lengths) before any read.

use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

/// Runs `f`, returning `fallback` if it panics (the panic is reported by
/// `report`, then swallowed: unwinding into C is undefined behaviour).
pub(crate) fn guard<T>(fallback: T, report: impl FnOnce(&str), f: impl FnOnce() -> T) -> T {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(v) => v,
        Err(p) => {
            let what = p
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| p.downcast_ref::<&str>().copied())
                .unwrap_or("unknown panic");
            report(&format!("internal error (please report): {what}"));
            fallback
        }
    }
}

/// A C string as Rust text (`None` for a null pointer).
///
/// # Safety
/// `p` is null or points to a NUL-terminated string.
pub(crate) unsafe fn text(p: *const c_char) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: non-null and NUL-terminated by the caller's contract.
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }
}

/// `n` elements at `p` (empty for `n = 0`, whatever `p`; `None` for a null
/// pointer with `n > 0`).
///
/// # Safety
/// `p` is null or points to `n` initialized elements.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: non-null, n elements by the caller's contract.
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// Mutable version of [`slice`].
///
/// # Safety
/// `p` is null or points to `n` writable elements.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: non-null, n writable elements by the caller's contract.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// The folder of an FMI 2.0 resource location: a `file:` URI
/// (`file:///dir/resources/`, `file:/dir/resources`, percent-encoded) or,
/// as some importers pass, a plain path.
pub(crate) fn resources_from_uri(uri: &str) -> Result<PathBuf, String> {
    let path = if let Some(rest) = uri.strip_prefix("file://") {
        // file://host/path: only the empty host and localhost are local
        let rest = rest.strip_prefix("localhost").unwrap_or(rest);
        if !rest.starts_with('/') {
            return Err(format!("resource location `{uri}` is not on this host"));
        }
        rest.to_string()
    } else if let Some(rest) = uri.strip_prefix("file:") {
        rest.to_string()
    } else if uri.contains("://") {
        return Err(format!("resource location `{uri}` is not a file: URI"));
    } else {
        uri.to_string()
    };
    Ok(PathBuf::from(percent_decode(&path)?))
}

fn percent_decode(s: &str) -> Result<String, String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = s.get(i + 1..i + 3).and_then(|h| u8::from_str_radix(h, 16).ok());
            match hex {
                Some(v) => out.push(v),
                None => return Err(format!("bad percent escape in `{s}`")),
            }
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| format!("`{s}` is not UTF-8 once decoded"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_uris() {
        assert_eq!(resources_from_uri("file:///tmp/a%20b/resources/").unwrap(), PathBuf::from("/tmp/a b/resources/"));
        assert_eq!(resources_from_uri("file:/tmp/x").unwrap(), PathBuf::from("/tmp/x"));
        assert_eq!(resources_from_uri("file://localhost/tmp/x").unwrap(), PathBuf::from("/tmp/x"));
        assert_eq!(resources_from_uri("/tmp/x").unwrap(), PathBuf::from("/tmp/x"));
        assert!(resources_from_uri("http://example.org/r").is_err());
        assert!(resources_from_uri("file://other/tmp").is_err());
        assert!(resources_from_uri("file:///tmp/%zz").is_err());
    }

    #[test]
    fn a_panic_becomes_the_fallback() {
        let mut said = String::new();
        let v = guard(7, |m| said = m.to_string(), || -> i32 { panic!("boom") });
        assert_eq!(v, 7);
        assert!(said.contains("boom"));
    }
}
