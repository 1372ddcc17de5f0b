//! The GPU context: a headless wgpu adapter, device and queue, owned by the caller and lent to
//! every camera (`Camera::render(&mut self, gpu: &Gpu, world: &World)`).
//!
//! With no GPU, wgpu runs on Mesa's llvmpipe: OpenGL through EGL (`libegl1-mesa`, present on
//! most Linux machines) or Vulkan through lavapipe (Debian's `mesa-vulkan-drivers`).

use std::fmt;
use std::str::FromStr;
use std::sync::{Arc, Mutex};

use crate::{Error, Result};

/// Which wgpu backend to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Backend {
    /// Whatever works: `WGPU_BACKEND` if set, else Vulkan or OpenGL, preferring a hardware
    /// adapter, then Vulkan (lavapipe is faster than llvmpipe's GL here).
    #[default]
    Auto,
    /// OpenGL (ES) through EGL.
    Gl,
    /// Vulkan.
    Vulkan,
}

impl Backend {
    /// The name `--backend` takes for it.
    pub fn name(&self) -> &'static str {
        match self {
            Backend::Auto => "auto",
            Backend::Gl => "gl",
            Backend::Vulkan => "vulkan",
        }
    }
}

impl FromStr for Backend {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "auto" => Ok(Backend::Auto),
            "gl" | "gles" | "opengl" => Ok(Backend::Gl),
            "vulkan" | "vk" => Ok(Backend::Vulkan),
            other => Err(Error::Arg {
                arg: "--backend",
                message: format!("expected auto, gl or vulkan, got `{other}`"),
            }),
        }
    }
}

impl fmt::Display for Backend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Backend::Auto => "auto",
            Backend::Gl => "gl",
            Backend::Vulkan => "vulkan",
        })
    }
}

/// The adapter search in full, for [`Gpu::with_options`]. [`Gpu::new`] fills it from a
/// [`Backend`] and wgpu's environment variables.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GpuOptions {
    /// Backends to look for adapters on.
    pub backends: wgpu::Backends,
    /// Keep only adapters whose name contains this (case-insensitive), as `WGPU_ADAPTER_NAME`.
    pub adapter_name: Option<String>,
    /// Among equally good adapters, prefer this backend.
    pub prefer: Option<wgpu::Backend>,
}

impl GpuOptions {
    /// The search for `backend`. `Auto` honours `WGPU_BACKEND`; every choice honours
    /// `WGPU_ADAPTER_NAME`.
    pub fn from_backend(backend: Backend) -> GpuOptions {
        let adapter_name = std::env::var("WGPU_ADAPTER_NAME")
            .ok()
            .filter(|s| !s.is_empty());
        let (backends, prefer) = match backend {
            Backend::Auto => (
                wgpu::Backends::from_env().unwrap_or(wgpu::Backends::VULKAN | wgpu::Backends::GL),
                Some(wgpu::Backend::Vulkan),
            ),
            Backend::Gl => (wgpu::Backends::GL, None),
            Backend::Vulkan => (wgpu::Backends::VULKAN, None),
        };
        GpuOptions {
            backends,
            adapter_name,
            prefer,
        }
    }
}

/// A headless GPU: adapter, device and queue. Errors that wgpu reports outside a `Result`
/// (validation, out of memory) are caught and returned by the next call that checks them.
pub struct Gpu {
    /// The wgpu instance.
    pub instance: wgpu::Instance,
    /// The adapter in use.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// The device's queue.
    pub queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    errors: Arc<Mutex<Option<String>>>,
}

impl fmt::Debug for Gpu {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Gpu").field("adapter", &self.info).finish()
    }
}

fn backend_list(b: wgpu::Backends) -> String {
    let names: Vec<&str> = [
        (wgpu::Backends::VULKAN, "vulkan"),
        (wgpu::Backends::GL, "gl"),
        (wgpu::Backends::METAL, "metal"),
        (wgpu::Backends::DX12, "dx12"),
        (wgpu::Backends::BROWSER_WEBGPU, "webgpu"),
        (wgpu::Backends::NOOP, "noop"),
    ]
    .into_iter()
    .filter(|(f, _)| b.contains(*f))
    .map(|(_, n)| n)
    .collect();
    if names.is_empty() {
        "none".into()
    } else {
        names.join(",")
    }
}

const HOW_TO_FIX: &str = "to fix: install Mesa's software drivers (Debian/Ubuntu: \
`apt-get install mesa-vulkan-drivers libegl1-mesa` or `libegl-mesa0`), or pick another \
backend (`--backend gl|vulkan`, or WGPU_BACKEND=gl), or unset WGPU_ADAPTER_NAME";

impl Gpu {
    /// Opens a headless GPU on `backend`. No adapter is an [`Error::Gpu`] that lists what was
    /// tried and how to fix it.
    pub fn new(backend: Backend) -> Result<Gpu> {
        if matches!(backend, Backend::Auto) {
            super::gpu_env::check_wgpu_backend()?; // issue 14: a named error, not "install Mesa"
        }
        Self::with_options(&GpuOptions::from_backend(backend))
    }

    /// Opens a headless GPU with a fully specified adapter search.
    pub fn with_options(opts: &GpuOptions) -> Result<Gpu> {
        Self::open(opts, wgpu::InstanceDescriptor::new_without_display_handle())
    }

    /// Opens a GPU whose instance knows the window system's display (`followbot play`), so
    /// that it can present to a window's surface (the GL backend needs the display when the
    /// instance is made). The headless path ([`Gpu::new`]) is unchanged.
    pub fn with_display(
        backend: Backend,
        display: Box<dyn wgpu::wgt::WgpuHasDisplayHandle>,
    ) -> Result<Gpu> {
        Self::open(
            &GpuOptions::from_backend(backend),
            wgpu::InstanceDescriptor::new_with_display_handle(display),
        )
    }

    fn open(opts: &GpuOptions, mut desc: wgpu::InstanceDescriptor) -> Result<Gpu> {
        desc.backends = opts.backends;
        // Instance flags (validation, debug) from WGPU_VALIDATION / WGPU_DEBUG.
        desc.flags = desc.flags.with_env();
        let instance = wgpu::Instance::new(desc);
        let all = pollster::block_on(instance.enumerate_adapters(opts.backends));
        let found: Vec<String> = all
            .iter()
            .map(|a| {
                let i = a.get_info();
                format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type)
            })
            .collect();
        let wanted = opts.adapter_name.as_ref().map(|s| s.to_lowercase());
        let mut candidates: Vec<wgpu::Adapter> = all
            .into_iter()
            .filter(|a| {
                wanted
                    .as_ref()
                    .is_none_or(|w| a.get_info().name.to_lowercase().contains(w))
            })
            .collect();
        // Hardware first, then the preferred backend; the sort is stable, so wgpu's order
        // breaks the remaining ties.
        candidates.sort_by_key(|a| {
            let i = a.get_info();
            let software = matches!(i.device_type, wgpu::DeviceType::Cpu);
            let not_preferred = opts.prefer.is_some_and(|p| p != i.backend);
            (software, not_preferred)
        });
        let Some(adapter) = candidates.into_iter().next() else {
            let filter = match &opts.adapter_name {
                Some(n) => format!(" whose name contains `{n}` (WGPU_ADAPTER_NAME)"),
                None => String::new(),
            };
            let seen = if found.is_empty() {
                "none".to_string()
            } else {
                found.join("; ")
            };
            return Err(Error::Gpu(format!(
                "no adapter{filter} on backends [{}]; adapters found: {seen}; {HOW_TO_FIX}",
                backend_list(opts.backends)
            )));
        };
        let info = adapter.get_info();
        // The adapter's own limits, so that large images fit wherever the adapter allows.
        let limits = wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits());
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("followbot"),
            required_features: wgpu::Features::empty(),
            required_limits: limits,
            ..Default::default()
        }))
        .map_err(|e| {
            Error::Gpu(format!(
                "adapter {} ({:?}): cannot open a device: {e}",
                info.name, info.backend
            ))
        })?;
        // wgpu panics on errors nobody captures: keep the first one for `check` instead.
        let errors = Arc::new(Mutex::new(None::<String>));
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            if let Ok(mut slot) = sink.lock() {
                slot.get_or_insert_with(|| e.to_string());
            }
        }));
        tracing::info!(adapter = %info.name, backend = ?info.backend, "GPU device opened");
        Ok(Gpu {
            instance,
            adapter,
            device,
            queue,
            info,
            errors,
        })
    }

    /// The adapter's name, for example `llvmpipe (LLVM 15.0.6, 256 bits)`.
    pub fn adapter_name(&self) -> &str {
        &self.info.name
    }

    /// Everything wgpu says about the adapter.
    pub fn adapter_info(&self) -> &wgpu::AdapterInfo {
        &self.info
    }

    /// The backend in use, lower case: `vulkan`, `gl`, ...
    pub fn backend_name(&self) -> String {
        self.info.backend.to_str().to_string()
    }

    /// Returns the first error wgpu reported since the last check, as an [`Error::Gpu`].
    pub fn check(&self) -> Result<()> {
        let taken = match self.errors.lock() {
            Ok(mut slot) => slot.take(),
            Err(_) => Some("error sink poisoned".to_string()),
        };
        match taken {
            Some(e) => Err(Error::Gpu(format!("{}: {e}", self.info.name))),
            None => Ok(()),
        }
    }
}
