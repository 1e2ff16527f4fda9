//! What the shaders read per frame, view and draw: the f64 matrices of a view, its
//! [`ViewRecord`] (section plane, light, grid), the packing of records at dynamic
//! offsets, and the GPU buffers and bind groups that hold them.

use glam::{DMat4, DVec3};
use riss_math::{DepthRange, Projection};

use crate::gpu::{self, DrawRecord, FrameUniform, OverlayVertex, VIEW_ORTHOGRAPHIC, ViewRecord};
use crate::plan::Plan;
use crate::{RenderMode, Shading, View, grid_spacing};

/// The grid's window depth: behind everything.
const GRID_DEPTH: f64 = 0.999_999;
/// Direction towards the headlight in view space: from the camera, a little up and left.
const LIGHT_IN_VIEW: DVec3 = DVec3::new(-0.3, 0.4, 1.0);

/// The f64 matrices of one view.
pub(crate) struct ViewMatrices {
    pub view_from_world: DMat4,
    pub clip_from_world: DMat4,
    pub world_from_clip: DMat4,
    pub aspect: f64,
}

impl ViewMatrices {
    /// The matrices for the view's camera and the aspect of its rectangle; an error for a
    /// degenerate camera or rectangle, or a `clip_from_world` without a finite inverse.
    pub fn new(view: &View) -> Result<Self, riss_math::MathError> {
        let aspect = view.rect.viewport().aspect()?;
        let view_from_world = view.camera.view_from_world()?;
        let clip_from_world =
            view.camera.clip_from_view(aspect, DepthRange::ZeroToOne)? * view_from_world;
        let world_from_clip = clip_from_world.inverse();
        if !world_from_clip.is_finite() {
            return Err(riss_math::MathError::SingularMatrix);
        }
        Ok(Self {
            view_from_world,
            clip_from_world,
            world_from_clip,
            aspect,
        })
    }
}

/// The record of one view: its rectangle, section plane and light in view space, the
/// grid of an orthographic view or the floor grid of a perspective one, and flags.
pub(crate) fn view_record(view: &View, m: &ViewMatrices) -> ViewRecord {
    let r = view.rect;
    let clip_plane = match view.section {
        Some(plane) => {
            let normal = m.view_from_world.transform_vector3(plane.normal());
            let point = m
                .view_from_world
                .transform_point3(plane.normal() * plane.d());
            let normal = normal.normalize_or_zero();
            [
                normal.x as f32,
                normal.y as f32,
                normal.z as f32,
                normal.dot(point) as f32,
            ]
        }
        None => [0.0; 4],
    };
    let light = LIGHT_IN_VIEW.normalize().as_vec3();
    let mut record = ViewRecord {
        rect: [r.x as f32, r.y as f32, r.width as f32, r.height as f32],
        clip_plane,
        light: light.extend(0.0).to_array(),
        grid_fine: [0.0; 4],
        grid_coarse: [0.0; 4],
        axis_x: [0.0; 4],
        axis_y: [0.0; 4],
        axis_z: [0.0; 4],
        params: [1.0, 0.0, 0.0, 0.0],
        floor_right: [0.0; 4],
        floor_up: [0.0; 4],
        floor_forward: [0.0; 4],
        floor_eye: [0.0; 4],
        floor_eye_exact: [0.0; 4],
        flags: [
            match view.mode {
                RenderMode::Shaded => 0,
                RenderMode::Wireframe => 1,
                RenderMode::XRay => 2,
            },
            match view.shading {
                Shading::Smooth => 0,
                Shading::Flat => 1,
            },
            if view.camera.is_orthographic() {
                VIEW_ORTHOGRAPHIC
            } else {
                0
            },
            u32::from(view.overlays.grid),
        ],
    };
    if let Projection::Perspective { fovy, .. } = view.camera.projection
        && view.overlays.grid
    {
        // The floor grid: spacing from the scale at the focus distance (the camera
        // centre), fading out at twenty times that distance.
        let focus = view.camera.eye.distance(view.camera.center).max(1e-9);
        let tan_y = (fovy * 0.5).tan();
        let pixels_per_unit = f64::from(r.height) / (2.0 * focus * tan_y);
        if let Some(spacing) = grid_spacing(pixels_per_unit) {
            let right = m.view_from_world.row(0).truncate();
            let up = m.view_from_world.row(1).truncate();
            let forward = -m.view_from_world.row(2).truncate();
            let eye = view.camera.eye;
            let f = |v: DVec3, w: f64| [v.x as f32, v.y as f32, v.z as f32, w as f32];
            record.floor_right = f(right * tan_y * m.aspect, spacing.minor);
            record.floor_up = f(up * tan_y, spacing.major);
            record.floor_forward = f(forward, focus * 20.0);
            record.floor_eye = f(
                DVec3::new(
                    eye.x.rem_euclid(spacing.major),
                    eye.y,
                    eye.z.rem_euclid(spacing.major),
                ),
                0.0,
            );
            record.floor_eye_exact = f(eye, 0.0);
            record.params = [GRID_DEPTH as f32, pixels_per_unit as f32, 0.0, 0.0];
        }
    }
    if let Projection::Orthographic { height, .. } = view.camera.projection {
        let half_height = height * 0.5;
        let half_width = half_height * m.aspect;
        let pixels_per_unit = f64::from(r.height) / height;
        if let Some(spacing) = grid_spacing(pixels_per_unit) {
            // Screen right and up in world space: the first two rows of view_from_world.
            let right = m.view_from_world.row(0).truncate();
            let up = m.view_from_world.row(1).truncate();
            let forward = -m.view_from_world.row(2).truncate();
            let a = view.camera.center.dot(right);
            let b = view.camera.center.dot(up);
            record.grid_fine = [
                a.rem_euclid(spacing.major) as f32,
                b.rem_euclid(spacing.major) as f32,
                half_width as f32,
                half_height as f32,
            ];
            record.grid_coarse = [
                a as f32,
                b as f32,
                spacing.minor as f32,
                spacing.major as f32,
            ];
            if view.overlays.axes {
                let axis = |e: DVec3| {
                    let in_plane = e.dot(forward).abs() < 1e-9;
                    [
                        e.dot(right) as f32,
                        e.dot(up) as f32,
                        if in_plane { 1.0 } else { 0.0 },
                        0.0,
                    ]
                };
                record.axis_x = axis(DVec3::X);
                record.axis_y = axis(DVec3::Y);
                record.axis_z = axis(DVec3::Z);
            }
            // In an orthographic view every plane parallel to the view plane projects
            // the same; the grid is drawn behind all geometry, so that it never cuts
            // through a model or shows over a face that lies in its plane.
            record.params = [GRID_DEPTH as f32, pixels_per_unit as f32, 0.0, 0.0];
        }
    }
    record
}

/// The per-frame uniform for a target of `width` x `height` in `color_format`.
pub(crate) fn frame_uniform(
    width: u32,
    height: u32,
    color_format: wgpu::TextureFormat,
) -> FrameUniform {
    FrameUniform {
        target_size: [width as f32, height as f32],
        encode_srgb: u32::from(!color_format.is_srgb()),
        pad: 0,
    }
}

/// Where the records of a frame lie in the records buffer: draw records first, then view
/// records, each `stride` bytes apart (a multiple of the device's uniform alignment).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct RecordOffsets {
    pub stride: u64,
    pub view_base: usize,
}

impl RecordOffsets {
    /// The dynamic offset of draw record `record`.
    pub fn draw(&self, record: u32) -> u32 {
        (record as usize * self.stride as usize) as u32
    }

    /// The dynamic offset of the record of view `view`.
    pub fn view(&self, view: usize) -> u32 {
        ((self.view_base + view) * self.stride as usize) as u32
    }
}

/// The bytes of the records buffer: `draws`, then `views`, each at a multiple of
/// `stride`, and at least two strides long.
pub(crate) fn pack_records(
    draws: &[DrawRecord],
    views: &[ViewRecord],
    stride: u64,
) -> (Vec<u8>, RecordOffsets) {
    let offsets = RecordOffsets {
        stride,
        view_base: draws.len(),
    };
    let stride = stride as usize;
    let mut records = vec![0u8; (draws.len() + views.len()) * stride];
    for (i, record) in draws.iter().enumerate() {
        let bytes = bytemuck::bytes_of(record);
        records[i * stride..i * stride + bytes.len()].copy_from_slice(bytes);
    }
    for (i, record) in views.iter().enumerate() {
        let bytes = bytemuck::bytes_of(record);
        let at = (offsets.view_base + i) * stride;
        records[at..at + bytes.len()].copy_from_slice(bytes);
    }
    // The record window must fit even when there is no draw record at offset 0.
    records.resize(records.len().max(2 * stride), 0);
    (records, offsets)
}

/// The GPU side: the frame uniform, the records, selection and overlay buffers, and the
/// two bind groups (frame: uniform and selection; records: draw and view windows).
pub(crate) struct Uniforms {
    pub frame_layout: wgpu::BindGroupLayout,
    pub record_layout: wgpu::BindGroupLayout,
    frame_uniform: wgpu::Buffer,
    /// Draw records, then view records, each at a multiple of `record_stride`.
    records_buffer: DynamicBuffer,
    selection_buffer: DynamicBuffer,
    overlay_buffer: DynamicBuffer,
    pub frame_group: wgpu::BindGroup,
    pub record_group: wgpu::BindGroup,
    record_stride: u64,
}

impl Uniforms {
    /// The layouts, buffers and bind groups on `device`.
    pub fn new(device: &wgpu::Device) -> Self {
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("riss frame"),
            entries: &[
                layout_entry(0, wgpu::BufferBindingType::Uniform, false, None),
                layout_entry(
                    1,
                    wgpu::BufferBindingType::Storage { read_only: true },
                    false,
                    None,
                ),
            ],
        });
        let record_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("riss records"),
            entries: &[
                layout_entry(
                    0,
                    wgpu::BufferBindingType::Uniform,
                    true,
                    wgpu::BufferSize::new(size_of::<DrawRecord>() as u64),
                ),
                layout_entry(
                    1,
                    wgpu::BufferBindingType::Uniform,
                    true,
                    wgpu::BufferSize::new(size_of::<ViewRecord>() as u64),
                ),
            ],
        });
        let alignment = u64::from(device.limits().min_uniform_buffer_offset_alignment).max(1);
        let record_stride = gpu::RECORD_STRIDE.div_ceil(alignment) * alignment;
        let frame_uniform = create_buffer(
            device,
            "riss frame uniform",
            size_of::<FrameUniform>() as u64,
            wgpu::BufferUsages::UNIFORM,
        );
        let records_buffer =
            DynamicBuffer::new(device, "riss records", wgpu::BufferUsages::UNIFORM);
        let selection_buffer =
            DynamicBuffer::new(device, "riss selection", wgpu::BufferUsages::STORAGE);
        let overlay_buffer = DynamicBuffer::new(device, "riss overlay", wgpu::BufferUsages::VERTEX);
        let frame_group =
            create_frame_group(device, &frame_layout, &frame_uniform, &selection_buffer);
        let record_group = create_record_group(device, &record_layout, &records_buffer);
        Self {
            frame_layout,
            record_layout,
            frame_uniform,
            records_buffer,
            selection_buffer,
            overlay_buffer,
            frame_group,
            record_group,
            record_stride,
        }
    }

    /// The overlay vertices of the last [`Uniforms::write`].
    pub fn overlay_vertices(&self) -> &wgpu::Buffer {
        &self.overlay_buffer.buffer
    }

    /// Writes a frame's uniform, records, selection bits and overlay vertices, growing
    /// buffers (and remaking the bind groups that name them) as needed; returns where the
    /// records lie.
    pub fn write(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &FrameUniform,
        plan: &Plan,
    ) -> RecordOffsets {
        queue.write_buffer(&self.frame_uniform, 0, bytemuck::bytes_of(frame));
        let (records, offsets) =
            pack_records(&plan.draw_records, &plan.view_records, self.record_stride);
        if self.records_buffer.write(device, queue, &records) {
            self.record_group =
                create_record_group(device, &self.record_layout, &self.records_buffer);
        }
        if self
            .selection_buffer
            .write(device, queue, bytemuck::cast_slice(&plan.selection_words))
        {
            self.frame_group = create_frame_group(
                device,
                &self.frame_layout,
                &self.frame_uniform,
                &self.selection_buffer,
            );
        }
        let overlay: &[OverlayVertex] = &plan.overlay;
        self.overlay_buffer
            .write(device, queue, bytemuck::cast_slice(overlay));
        offsets
    }
}

/// A growable GPU buffer.
struct DynamicBuffer {
    buffer: wgpu::Buffer,
    capacity: u64,
    usage: wgpu::BufferUsages,
    label: &'static str,
}

impl DynamicBuffer {
    fn new(device: &wgpu::Device, label: &'static str, usage: wgpu::BufferUsages) -> Self {
        let capacity = 4096;
        Self {
            buffer: create_buffer(device, label, capacity, usage),
            capacity,
            usage,
            label,
        }
    }

    /// Writes `data`, growing the buffer if needed; returns whether it was recreated.
    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, data: &[u8]) -> bool {
        let needed = (data.len() as u64).max(16);
        let mut grown = false;
        if needed > self.capacity {
            self.capacity = needed.next_power_of_two();
            self.buffer = create_buffer(device, self.label, self.capacity, self.usage);
            grown = true;
        }
        if !data.is_empty() {
            queue.write_buffer(&self.buffer, 0, data);
        }
        grown
    }
}

fn create_buffer(
    device: &wgpu::Device,
    label: &str,
    size: u64,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: usage | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

fn layout_entry(
    binding: u32,
    ty: wgpu::BufferBindingType,
    has_dynamic_offset: bool,
    min_binding_size: Option<wgpu::BufferSize>,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset,
            min_binding_size,
        },
        count: None,
    }
}

fn create_frame_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    frame: &wgpu::Buffer,
    selection: &DynamicBuffer,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("riss frame"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: frame.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: selection.buffer.as_entire_binding(),
            },
        ],
    })
}

/// The draw and view record windows into the records buffer (dynamic offsets).
fn create_record_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    records: &DynamicBuffer,
) -> wgpu::BindGroup {
    let window = |size: usize| {
        wgpu::BindingResource::Buffer(wgpu::BufferBinding {
            buffer: &records.buffer,
            offset: 0,
            size: wgpu::BufferSize::new(size as u64),
        })
    };
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("riss records"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: window(size_of::<DrawRecord>()),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: window(size_of::<ViewRecord>()),
            },
        ],
    })
}

#[cfg(test)]
mod tests {
    use bytemuck::Zeroable;
    use glam::Vec3;
    use riss_math::{Plane, Projection};

    use super::*;
    use crate::test_support::{bare_view, front};
    use crate::{Overlays, PixelRect};

    fn record_of(view: &View) -> ViewRecord {
        view_record(view, &ViewMatrices::new(view).unwrap())
    }

    #[test]
    fn the_section_plane_moves_into_view_space() {
        let mut view = bare_view(
            front(DVec3::new(3.0, -1.0, 2.0), 4.0),
            PixelRect::full(64, 32),
        );
        view.camera.eye = DVec3::new(7.0, 4.0, 9.0);
        let plane = Plane::from_normal_d(DVec3::new(1.0, 1.0, -0.5), 1.5).unwrap();
        view.section = Some(plane);
        let m = ViewMatrices::new(&view).unwrap();
        let [x, y, z, d] = view_record(&view, &m).clip_plane.map(f64::from);
        for point in [
            DVec3::ZERO,
            DVec3::new(2.0, -3.0, 0.5),
            DVec3::new(-10.0, 4.0, 7.0),
        ] {
            let in_view = m.view_from_world.transform_point3(point);
            let distance = DVec3::new(x, y, z).dot(in_view) - d;
            assert!(
                (distance - plane.signed_distance(point)).abs() < 1e-5,
                "{point}: {distance} vs {}",
                plane.signed_distance(point)
            );
        }
        view.section = None;
        assert_eq!(record_of(&view).clip_plane, [0.0; 4]);
    }

    #[test]
    fn an_orthographic_record_holds_its_grid_and_the_world_axes_in_its_plane() {
        // 10 pixels per unit: minor lines every 2 units, major every 20.
        let view = View {
            mode: RenderMode::Wireframe,
            shading: Shading::Flat,
            ..View::new(
                front(DVec3::new(3.0, 24.0, 0.0), 10.0),
                PixelRect::new(5, 6, 200, 100),
            )
        };
        let record = record_of(&view);
        assert_eq!(record.rect, [5.0, 6.0, 200.0, 100.0]);
        assert_eq!(record.flags, [1, 1, VIEW_ORTHOGRAPHIC, 1]);
        // The centre modulo the major spacing, and the half extents (aspect 2).
        assert_eq!(record.grid_fine, [3.0, 4.0, 10.0, 5.0]);
        assert_eq!(record.grid_coarse, [3.0, 24.0, 2.0, 20.0]);
        // X and Y lie in the Front view's plane; Z points at the viewer.
        assert_eq!(record.axis_x, [1.0, 0.0, 1.0, 0.0]);
        assert_eq!(record.axis_y, [0.0, 1.0, 1.0, 0.0]);
        assert_eq!(record.axis_z, [0.0, 0.0, 0.0, 0.0]);
        assert_eq!(record.params, [GRID_DEPTH as f32, 10.0, 0.0, 0.0]);
        assert_eq!(record.floor_forward, [0.0; 4]);
        let light = Vec3::from_slice(&record.light[..3]);
        assert!((light.length() - 1.0).abs() < 1e-6 && light.z > 0.0);

        let no_axes = View {
            overlays: Overlays {
                axes: false,
                grid: false,
                ..Overlays::default()
            },
            ..view
        };
        let record = record_of(&no_axes);
        assert_eq!(record.flags[3], 0);
        assert_eq!(record.axis_x, [0.0; 4]);
    }

    #[test]
    fn a_perspective_record_holds_the_floor_grid_for_the_focus_distance() {
        let eye = DVec3::new(31.0, 5.0, -47.0);
        let camera = riss_math::Camera {
            eye,
            center: DVec3::new(28.0, 1.0, -47.0),
            up: DVec3::Y,
            projection: Projection::Perspective {
                fovy: 60f64.to_radians(),
                near: 0.1,
                far: 1000.0,
            },
        };
        let view = View::new(camera, PixelRect::full(160, 100));
        let record = record_of(&view);
        let focus = 5.0;
        let pixels_per_unit = 100.0 / (2.0 * focus * 30f64.to_radians().tan());
        let spacing = grid_spacing(pixels_per_unit).unwrap();
        assert_eq!(record.flags[2], 0);
        assert_eq!(
            record.params,
            [GRID_DEPTH as f32, pixels_per_unit as f32, 0.0, 0.0]
        );
        assert_eq!(record.floor_forward[3], (focus * 20.0) as f32);
        assert_eq!(record.floor_right[3], spacing.minor as f32);
        assert_eq!(record.floor_up[3], spacing.major as f32);
        assert_eq!(record.floor_eye_exact, [31.0, 5.0, -47.0, 0.0]);
        // The eye wrapped into one major cell horizontally (f32 keeps it small).
        let wrapped = |v: f64| v.rem_euclid(spacing.major) as f32;
        assert_eq!(record.floor_eye, [wrapped(31.0), 5.0, wrapped(-47.0), 0.0]);
        assert_eq!(record.grid_fine, [0.0; 4]);

        let no_grid = View {
            overlays: Overlays {
                grid: false,
                ..Overlays::default()
            },
            ..view
        };
        let record = record_of(&no_grid);
        assert_eq!(record.params, [1.0, 0.0, 0.0, 0.0]);
        assert_eq!(record.floor_eye_exact, [0.0; 4]);
    }

    #[test]
    fn records_are_packed_draws_first_each_at_a_multiple_of_the_stride() {
        let draw = |i: u32| DrawRecord {
            ids: [i + 1, 0, 0, 0],
            ..DrawRecord::zeroed()
        };
        let view = |i: u32| ViewRecord {
            flags: [i + 10, 0, 0, 0],
            ..ViewRecord::zeroed()
        };
        for stride in [256, 512] {
            let draws = [draw(0), draw(1)];
            let views = [view(0), view(1), view(2)];
            let (bytes, offsets) = pack_records(&draws, &views, stride);
            assert_eq!(bytes.len(), 5 * stride as usize);
            for (i, record) in draws.iter().enumerate() {
                let at = offsets.draw(i as u32) as usize;
                assert_eq!(at, i * stride as usize);
                let size = size_of::<DrawRecord>();
                assert_eq!(&bytes[at..at + size], bytemuck::bytes_of(record));
                assert!(
                    bytes[at + size..at + stride as usize]
                        .iter()
                        .all(|&b| b == 0)
                );
            }
            for (i, record) in views.iter().enumerate() {
                let at = offsets.view(i) as usize;
                assert_eq!(at, (2 + i) * stride as usize);
                let size = size_of::<ViewRecord>();
                assert_eq!(&bytes[at..at + size], bytemuck::bytes_of(record));
            }
        }
        // Without records the buffer still holds both bound windows.
        let (bytes, offsets) = pack_records(&[], &[], 256);
        assert_eq!(bytes, vec![0; 512]);
        assert_eq!(offsets.view(0), 0);
    }

    #[test]
    fn the_shaders_encode_srgb_only_for_a_linear_target() {
        let frame = frame_uniform(640, 480, wgpu::TextureFormat::Bgra8Unorm);
        assert_eq!(frame.target_size, [640.0, 480.0]);
        assert_eq!(frame.encode_srgb, 1);
        let frame = frame_uniform(640, 480, wgpu::TextureFormat::Rgba8UnormSrgb);
        assert_eq!(frame.encode_srgb, 0);
    }
}
