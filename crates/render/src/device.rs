//! Adapter and device choice: a headless device on the best adapter, and the checks a
//! device given to [`crate::Renderer::from_device`] must pass.

use crate::RenderError;

/// The colour format of headless renderers (linear shading, sRGB storage).
pub const HEADLESS_COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Device features riss-render needs (see [`crate::Renderer::REQUIRED_FEATURES`]).
pub(crate) const REQUIRED_FEATURES: wgpu::Features = wgpu::Features::PRIMITIVE_INDEX;

/// How [`crate::Renderer::new_headless_with`] chooses an adapter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HeadlessOptions {
    /// The backends to try.
    pub backends: wgpu::Backends,
    /// Prefer a CPU adapter (lavapipe) over a GPU: golden images are made on lavapipe.
    pub prefer_cpu: bool,
}

impl Default for HeadlessOptions {
    /// Vulkan, Metal and DirectX 12 (or the backends `WGPU_BACKEND` names), GPUs first.
    /// OpenGL is left out: it has no primitive index.
    fn default() -> Self {
        Self {
            backends: wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY),
            prefer_cpu: false,
        }
    }
}

/// Waits for a wgpu future (riss-render has no executor of its own).
pub(crate) fn block_on<F: Future>(future: F) -> F::Output {
    pollster::block_on(future)
}

/// The order in which adapters are preferred, lowest first.
fn adapter_rank(info: &wgpu::AdapterInfo, prefer_cpu: bool) -> (u8, u8) {
    (
        device_type_rank(info.device_type, prefer_cpu),
        backend_rank(info.backend),
    )
}

fn device_type_rank(device_type: wgpu::DeviceType, prefer_cpu: bool) -> u8 {
    use wgpu::DeviceType::*;
    match (device_type, prefer_cpu) {
        (Cpu, true) => 0,
        (DiscreteGpu, _) => 1,
        (IntegratedGpu, _) => 2,
        (VirtualGpu, _) => 3,
        (Cpu, false) => 4,
        (Other, _) => 5,
    }
}

fn backend_rank(backend: wgpu::Backend) -> u8 {
    match backend {
        wgpu::Backend::Vulkan => 0,
        wgpu::Backend::Metal => 1,
        wgpu::Backend::Dx12 => 2,
        wgpu::Backend::Gl => 3,
        _ => 4,
    }
}

/// A device and queue on the best adapter with [`REQUIRED_FEATURES`], and that adapter.
pub(crate) fn request_headless(
    options: HeadlessOptions,
) -> Result<(wgpu::Device, wgpu::Queue, wgpu::AdapterInfo), RenderError> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: options.backends,
        ..wgpu::InstanceDescriptor::new_without_display_handle_from_env()
    });
    let adapters = block_on(instance.enumerate_adapters(options.backends));
    let mut seen = Vec::new();
    let mut usable = Vec::new();
    for adapter in adapters {
        let info = adapter.get_info();
        let has_features = adapter.features().contains(REQUIRED_FEATURES);
        seen.push(format!(
            "{} ({:?}, {:?}{})",
            info.name,
            info.backend,
            info.device_type,
            if has_features {
                ""
            } else {
                ", lacks PRIMITIVE_INDEX"
            }
        ));
        if has_features {
            usable.push((adapter, info));
        }
    }
    usable.sort_by_key(|(_, info)| adapter_rank(info, options.prefer_cpu));
    let Some((adapter, info)) = usable.into_iter().next() else {
        let details = if seen.is_empty() {
            format!("no adapter found for backends {:?}", options.backends)
        } else {
            format!("adapters found: {}", seen.join("; "))
        };
        return Err(RenderError::NoAdapter { details });
    };
    let (device, queue) = block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("riss-render"),
        required_features: REQUIRED_FEATURES,
        required_limits: adapter.limits(),
        ..Default::default()
    }))
    .map_err(|e| RenderError::RequestDevice(format!("{}: {e}", info.name)))?;
    Ok((device, queue, info))
}

/// Refuses a colour format riss-render does not draw into, and a device without
/// [`REQUIRED_FEATURES`].
pub(crate) fn check(
    device: &wgpu::Device,
    color_format: wgpu::TextureFormat,
) -> Result<(), RenderError> {
    check_color_format(color_format)?;
    let missing = REQUIRED_FEATURES - device.features();
    if !missing.is_empty() {
        return Err(RenderError::MissingFeatures(format!("{missing:?}")));
    }
    Ok(())
}

fn check_color_format(color_format: wgpu::TextureFormat) -> Result<(), RenderError> {
    use wgpu::TextureFormat as F;
    if matches!(
        color_format,
        F::Rgba8Unorm | F::Rgba8UnormSrgb | F::Bgra8Unorm | F::Bgra8UnormSrgb
    ) {
        Ok(())
    } else {
        Err(RenderError::UnsupportedFormat(color_format))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wgpu::DeviceType::*;

    #[test]
    fn gpus_come_first_unless_a_cpu_adapter_is_preferred() {
        let order = |prefer_cpu| {
            let mut types = [Other, Cpu, VirtualGpu, IntegratedGpu, DiscreteGpu];
            types.sort_by_key(|&t| device_type_rank(t, prefer_cpu));
            types
        };
        assert_eq!(
            order(false),
            [DiscreteGpu, IntegratedGpu, VirtualGpu, Cpu, Other]
        );
        assert_eq!(
            order(true),
            [Cpu, DiscreteGpu, IntegratedGpu, VirtualGpu, Other]
        );
    }

    #[test]
    fn vulkan_is_preferred_and_opengl_comes_last_of_the_named_backends() {
        use wgpu::Backend::*;
        let mut backends = [Gl, Dx12, Metal, Vulkan];
        backends.sort_by_key(|&b| backend_rank(b));
        assert_eq!(backends, [Vulkan, Metal, Dx12, Gl]);
        assert!(backend_rank(Noop) > backend_rank(Gl));
    }

    #[test]
    fn only_8_bit_rgba_and_bgra_colour_formats_are_accepted() {
        use wgpu::TextureFormat as F;
        for ok in [
            F::Rgba8Unorm,
            F::Rgba8UnormSrgb,
            F::Bgra8Unorm,
            F::Bgra8UnormSrgb,
        ] {
            assert!(check_color_format(ok).is_ok(), "{ok:?}");
        }
        for bad in [F::Rgba16Float, F::Rgb10a2Unorm, F::R8Unorm] {
            assert!(
                matches!(
                    check_color_format(bad),
                    Err(RenderError::UnsupportedFormat(f)) if f == bad
                ),
                "{bad:?}"
            );
        }
    }
}
