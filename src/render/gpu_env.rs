//! The `WGPU_BACKEND` variable, checked before wgpu reads it (issue 14): wgpu skips names it
//! does not know, so `WGPU_BACKEND=nonsense` would search no backend at all and fail with
//! advice to install drivers.

use crate::error::{Error, Result};

/// The names `WGPU_BACKEND` takes (comma-separated, any case), as wgpu reads them.
pub const WGPU_BACKEND_NAMES: [&str; 10] = [
    "vulkan", "vk", "gl", "gles", "opengl", "metal", "mtl", "dx12", "d3d12", "webgpu",
];

/// Checks `value` (the variable's text): every comma-separated name must be one wgpu knows.
/// `noop` is refused too: it has no adapter that draws.
pub fn check_backend_list(value: &str) -> Result<()> {
    for name in value.split(',') {
        let n = name.trim().to_lowercase();
        if !WGPU_BACKEND_NAMES.contains(&n.as_str()) {
            return Err(Error::Gpu(format!(
                "WGPU_BACKEND={value:?}: {:?} is not a backend; it takes a comma-separated list of {} (or unset it, or use --backend gl|vulkan)",
                name.trim(),
                WGPU_BACKEND_NAMES.join(", ")
            )));
        }
    }
    Ok(())
}

/// Checks `WGPU_BACKEND` when it is set (and not empty).
pub fn check_wgpu_backend() -> Result<()> {
    match std::env::var("WGPU_BACKEND") {
        Ok(v) if !v.trim().is_empty() => check_backend_list(&v),
        Ok(_) => Ok(()),
        Err(std::env::VarError::NotPresent) => Ok(()),
        Err(std::env::VarError::NotUnicode(v)) => Err(Error::Gpu(format!(
            "WGPU_BACKEND={v:?} is not text; it takes a comma-separated list of {}",
            WGPU_BACKEND_NAMES.join(", ")
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn issue14_wgpu_backend_nonsense_is_named() {
        let e = check_backend_list("nonsense")
            .expect_err("nonsense")
            .to_string();
        assert!(
            e.contains("WGPU_BACKEND") && e.contains("\"nonsense\""),
            "{e}"
        );
        assert!(e.contains("vulkan") && e.contains("gl"), "{e}");
        assert!(!e.contains("install"), "{e}");
        check_backend_list("gl").expect("gl");
        check_backend_list("Vulkan, GL").expect("a list, any case");
        assert!(check_backend_list("gl,").is_err(), "an empty name");
    }
}
