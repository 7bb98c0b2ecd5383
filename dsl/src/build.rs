//! Validation: syntax nodes into the scene. Every check that can fail names the token it is about.
//!
//! The checks are those of the core ([`snell_core::Renderer::new`], [`snell_core::Camera::rays`], the
//! shape and material constructors), made here first so that the error points at the source; values are
//! checked after conversion to the scene's numeric type, so `1e39` is out of range for `f32` and a
//! vector that is only zero in `f32` is still a zero vector.

use nom::sequence::preceded;
use nom::Parser;
use snell_core::{
    Antialias, AntialiasError, BindError, BuildFeature, Camera, CameraError, Component, Dielectric,
    FieldOfView, Light, Lobe, Material, MaterialError, Object, Pool, Real, RenderSettings, Rgb,
    Scene, Shape, Sky, Texture, TextureBinding, TextureTarget, TriangleUv, Vec3, DEFAULT_CONTRAST,
};

use crate::error::{ErrorKind, Fail};
use crate::lex;
use crate::names::{MaterialName, Names};
use crate::syntax::{
    AntialiasKind, CameraNode, ComponentNode, Int, LightNode, LobeKind, MaterialHead, Num,
    RenderNode, ShapeKind, ShapeNode, SkyNode, Statement, Vec3Tok,
};
#[cfg(feature = "textures")]
use crate::texture::{SelectNode, TextureNode};
#[cfg(feature = "textures")]
use crate::NamedImage;
use crate::{ParsedScene, SceneBuffers, DEFAULT_HEIGHT, DEFAULT_WIDTH};

/// Largest image side accepted.
pub(crate) const MAX_IMAGE_SIDE: u32 = 65535;

pub(crate) type Checked<'s, T> = Result<T, Fail<'s>>;

/// True when `v` is within the range `R` traces in. For fixed point that is the type's range (the
/// working range of coordinates and sizes is checked per shape by `check_limits`). For floats it is
/// smaller than the type's: the tracer squares distances (`|o - c|^2` in the sphere test, `|v|^2` in
/// every normalisation), and beyond `sqrt(MAX / 16)` (about 4.6e18 in `f32`, 3.4e153 in `f64`) those
/// squares overflow, so a scene at `1e19` would render as background without any sign of why.
pub(crate) fn in_range<R: Real>(v: f64) -> bool {
    R::representable(v) && (R::LIMITS.is_some() || R::representable(16.0 * v * v))
}

/// A number in `R`, finite and within the range `R` traces in ([`in_range`]).
pub(crate) fn real<'s, R: Real>(t: Num<'s>) -> Checked<'s, R> {
    let r = R::from_f64(t.v);
    if in_range::<R>(t.v) && r.is_finite() {
        Ok(r)
    } else {
        Err(Fail::new(t.span, ErrorKind::OutOfRange { ty: R::NAME }))
    }
}

/// The `k`-th word of a value's span (a vector's component), or the whole span if there is none (a grey
/// colour written as one number).
pub(crate) fn word_of(span: &str, k: usize) -> &str {
    let mut rest = span;
    for j in 0..=k {
        let Ok((r, w)) = preceded(lex::ws, lex::word).parse(rest) else {
            break;
        };
        if j == k {
            return w;
        }
        rest = r;
    }
    span
}

/// A vector in `R`, finite and within the range `R` traces in ([`in_range`]).
pub(crate) fn vector<'s, R: Real>(t: Vec3Tok<'s>) -> Checked<'s, Vec3<R>> {
    let v = Vec3::<R>::from_f64(t.v);
    match (0..3).find(|&k| !(in_range::<R>(t.v[k]) && v[k].is_finite())) {
        None => Ok(v),
        Some(k) => Err(Fail::new(
            word_of(t.span, k),
            ErrorKind::OutOfRange { ty: R::NAME },
        )),
    }
}

/// A vector in `R` that has a direction.
pub(crate) fn direction<'s, R: Real>(t: Vec3Tok<'s>, what: &'static str) -> Checked<'s, Vec3<R>> {
    let v = vector::<R>(t)?;
    match v.try_normalize() {
        Some(_) => Ok(v),
        None => Err(Fail::new(t.span, ErrorKind::ZeroVector { what })),
    }
}

/// A number in `R`, at least 0.
pub(crate) fn non_negative<'s, R: Real>(t: Num<'s>, what: &'static str) -> Checked<'s, R> {
    let r = real::<R>(t)?;
    if r >= R::ZERO {
        Ok(r)
    } else {
        Err(Fail::new(t.span, ErrorKind::Negative { what }))
    }
}

/// A number in `R`, above 0.
pub(crate) fn positive<'s, R: Real>(t: Num<'s>, what: &'static str) -> Checked<'s, R> {
    let r = real::<R>(t)?;
    if r > R::ZERO {
        Ok(r)
    } else {
        Err(Fail::new(t.span, ErrorKind::NotPositive { what }))
    }
}

/// A colour in `R`, every channel at least 0.
pub(crate) fn color<'s, R: Real>(t: Vec3Tok<'s>, what: &'static str) -> Checked<'s, Rgb<R>> {
    let v = vector::<R>(t)?;
    match (0..3).find(|&k| v[k] < R::ZERO) {
        None => Ok(Rgb::new(v.x, v.y, v.z)),
        Some(k) => Err(Fail::new(word_of(t.span, k), ErrorKind::Negative { what })),
    }
}

/// An index of refraction in `R`, at least 1.
pub(crate) fn ior<'s, R: Real>(t: Num<'s>) -> Checked<'s, R> {
    let r = real::<R>(t)?;
    if r >= R::ONE {
        Ok(r)
    } else {
        Err(Fail::new(t.span, ErrorKind::IorBelowOne))
    }
}

/// An integer in `min..=max`.
pub(crate) fn int_in<'s>(t: Int<'s>, min: u32, max: u32) -> Checked<'s, u32> {
    match u32::try_from(t.v) {
        Ok(v) if (min..=max).contains(&v) => Ok(v),
        _ => Err(Fail::new(t.span, ErrorKind::IntegerRange { min, max })),
    }
}

/// `sky { color C up V exponent N }`: `up` defaults to `0 1 0` (the default camera's), `exponent` to 1.
fn sky<'s, R: Real>(n: SkyNode<'s>) -> Checked<'s, Sky<R>> {
    let c = color::<R>(required(n.color, n.keyword, "color")?, "sky colour")?;
    let up = match n.up {
        Some(t) => direction::<R>(t, "sky up")?,
        None => Vec3::new(R::ZERO, R::ONE, R::ZERO),
    };
    let exponent = match n.exponent {
        Some(t) => int_in(t, 0, u32::from(Sky::<R>::MAX_EXPONENT))?,
        None => 1,
    };
    // Every way `Sky::new` can refuse has been checked above, with its location.
    Sky::new(c, up, exponent as u8)
        .map_err(|_| Fail::new(n.keyword, ErrorKind::ZeroVector { what: "sky up" }))
}

/// A key that has no default.
pub(crate) fn required<'s, T>(v: Option<T>, keyword: &'s str, key: &'static str) -> Checked<'s, T> {
    v.ok_or(Fail::new(keyword, ErrorKind::MissingKey { key }))
}

/// A statement that may appear once.
pub(crate) fn once<'s, T>(slot: &mut Option<T>, keyword: &'s str, v: T) -> Checked<'s, ()> {
    if slot.is_some() {
        return Err(Fail::new(keyword, ErrorKind::DuplicateStatement));
    }
    *slot = Some(v);
    Ok(())
}

/// A validated camera and where its parts were written.
struct CameraDef<'s, R> {
    camera: Camera<R>,
    node: CameraNode<'s>,
}

/// The scene being built.
pub(crate) struct Builder<'b, 'src, R> {
    objects: Pool<'b, Object<R>>,
    materials: Pool<'b, Material<R>>,
    lights: Pool<'b, Light<R>>,
    names: Names<'b, 'src>,
    image: Option<(&'src str, u32, u32)>,
    camera: Option<CameraDef<'src, R>>,
    background: Option<Rgb<R>>,
    sky: Option<Sky<R>>,
    ambient: Option<Rgb<R>>,
    outside_ior: Option<R>,
    settings: Option<RenderSettings<R>>,
    /// Where the number of samples was given (the `render` keyword if it was not), to locate a sample
    /// grid too fine for the numeric type.
    samples_at: Option<&'src str>,
    /// The material being read, between `material NAME {` and its `}`.
    material: Option<(MaterialHead<'src>, Material<R>)>,
    /// The `select` keyword of the material being read, if it has one.
    selecting: Option<&'src str>,
    textures: Pool<'b, Texture<'b, R>>,
    texture_names: Names<'b, 'src>,
    triangle_uvs: Pool<'b, TriangleUv<R>>,
    #[cfg(feature = "textures")]
    images: &'b [NamedImage<'b>],
}

impl<'b, 'src, R: Real> Builder<'b, 'src, R> {
    pub(crate) fn new(buffers: SceneBuffers<'b, 'src, R>) -> Self {
        Self {
            objects: buffers.objects,
            materials: buffers.materials,
            lights: buffers.lights,
            names: Names::new(buffers.material_names),
            image: None,
            camera: None,
            background: None,
            sky: None,
            ambient: None,
            outside_ior: None,
            settings: None,
            samples_at: None,
            material: None,
            selecting: None,
            textures: buffers.textures,
            texture_names: Names::new(buffers.texture_names),
            triangle_uvs: buffers.triangle_uvs,
            #[cfg(feature = "textures")]
            images: buffers.images,
        }
    }

    /// Validates one statement into the scene.
    pub(crate) fn statement(&mut self, s: Statement<'src>) -> Checked<'src, ()> {
        match s {
            Statement::Image {
                keyword,
                width,
                height,
            } => {
                let w = int_in(width, 1, MAX_IMAGE_SIDE)?;
                let h = int_in(height, 1, MAX_IMAGE_SIDE)?;
                once(&mut self.image, keyword, (keyword, w, h))
            }
            Statement::Background { keyword, color: c } => {
                let c = color(c, "background colour")?;
                once(&mut self.background, keyword, c)
            }
            Statement::Sky(n) => {
                let sky = sky::<R>(n)?;
                once(&mut self.sky, n.keyword, sky)
            }
            Statement::Ambient { keyword, color: c } => {
                let c = color(c, "ambient colour")?;
                once(&mut self.ambient, keyword, c)
            }
            Statement::OutsideIor { keyword, ior: n } => {
                let n = ior::<R>(n)?;
                once(&mut self.outside_ior, keyword, n)
            }
            Statement::Camera(n) => {
                let c = camera::<R>(n)?;
                once(&mut self.camera, n.keyword, c)
            }
            Statement::Render(n) => {
                let s = settings::<R>(n)?;
                once(&mut self.settings, n.keyword, s)?;
                self.samples_at = Some(n.samples.map_or(n.keyword, |t| t.span));
                Ok(())
            }
            Statement::Light(n) => self.light(n),
            Statement::Material(head) => self.begin_material(head),
            Statement::Shape(n) => self.shape(n),
            #[cfg(feature = "textures")]
            Statement::Texture(n) => self.texture(n),
        }
    }

    /// `texture NAME KIND { ... }`.
    #[cfg(feature = "textures")]
    fn texture(&mut self, n: TextureNode<'src>) -> Checked<'src, ()> {
        if self.texture_names.find(n.name.v).is_some() {
            return Err(Fail::new(n.name.span, ErrorKind::DuplicateTexture));
        }
        let t = crate::texture::texture::<R>(&n, self.images)?;
        let capacity = self
            .textures
            .capacity()
            .min(self.texture_names.capacity())
            .min(u16::MAX as usize + 1);
        let too_many = Fail::new(
            n.keyword,
            ErrorKind::TooMany {
                what: "textures",
                capacity,
            },
        );
        let index = self.textures.len();
        if index >= capacity {
            return Err(too_many);
        }
        self.textures.push(t).map_err(|_| too_many)?;
        self.texture_names
            .insert(MaterialName {
                name: n.name.v,
                index: index as u16,
            })
            .map_err(|_| too_many)
    }

    /// The index of a texture by name.
    fn texture_index(&self, name: crate::syntax::Name<'src>) -> Checked<'src, u16> {
        self.texture_names
            .find(name.v)
            .ok_or(Fail::new(name.span, ErrorKind::UnknownTexture))
    }

    /// `select { texture NAME materials A B }`: the material begun last selects between two others.
    #[cfg(feature = "textures")]
    pub(crate) fn select(&mut self, n: SelectNode<'src>) -> Checked<'src, ()> {
        let texture = self.texture_index(required(n.texture, n.keyword, "texture")?)?;
        let (a, b) = required(n.materials, n.keyword, "materials")?;
        let mut pair = [0u16; 2];
        for (slot, name) in pair.iter_mut().zip([a, b]) {
            let index = self
                .names
                .find(name.v)
                .ok_or(Fail::new(name.span, ErrorKind::UnknownMaterial))?;
            if self
                .materials
                .as_slice()
                .get(index as usize)
                .is_some_and(|m| m.selection().is_some())
            {
                return Err(Fail::new(name.span, ErrorKind::SelectOfSelect));
            }
            *slot = index;
        }
        let Some((_, m)) = &mut self.material else {
            return Err(Fail::new(n.keyword, ErrorKind::Expected("a statement")));
        };
        if !m.components().is_empty() || self.selecting.is_some() {
            return Err(Fail::new(n.keyword, ErrorKind::SelectAlone));
        }
        *m = Material::select(texture, pair);
        self.selecting = Some(n.keyword);
        Ok(())
    }

    fn light(&mut self, n: LightNode<'src>) -> Checked<'src, ()> {
        let position = vector::<R>(required(n.position, n.keyword, "position")?)?;
        let intensity = match n.intensity {
            Some(t) => color(t, "intensity")?,
            None => Rgb::splat(R::ONE),
        };
        let capacity = self.lights.capacity();
        self.lights
            .push(Light {
                position,
                intensity,
            })
            .map_err(|_| {
                Fail::new(
                    n.keyword,
                    ErrorKind::TooMany {
                        what: "lights",
                        capacity,
                    },
                )
            })
    }

    /// Starts a material: `material NAME {`.
    pub(crate) fn begin_material(&mut self, head: MaterialHead<'src>) -> Checked<'src, ()> {
        if self.names.find(head.name.v).is_some() {
            return Err(Fail::new(head.name.span, ErrorKind::DuplicateMaterial));
        }
        self.material = Some((head, Material::default()));
        Ok(())
    }

    /// Adds a component to the material begun last.
    pub(crate) fn component(&mut self, c: ComponentNode<'src>) -> Checked<'src, ()> {
        let component = component::<R>(&c)?;
        if self.selecting.is_some() {
            return Err(Fail::new(c.keyword, ErrorKind::SelectAlone));
        }
        let mut bindings = [None; 3];
        for (slot, (name, target)) in bindings.iter_mut().zip([
            (c.texture, TextureTarget::Color),
            (c.mask, TextureTarget::Weight),
            (c.inverse_mask, TextureTarget::InverseWeight),
        ]) {
            if let Some(name) = name {
                *slot = Some((name, target, self.texture_index(name)?));
            }
        }
        let Some((_, m)) = &mut self.material else {
            return Err(Fail::new(c.keyword, ErrorKind::Expected("a statement")));
        };
        let k = m.components().len() as u8;
        m.push(component).map_err(|e| {
            let kind = match e {
                MaterialError::TwoDielectrics => ErrorKind::TwoDielectrics,
                MaterialError::TooManyComponents => ErrorKind::TooManyComponents,
                // Checked above with the offending value's location; kept for completeness.
                MaterialError::BadValue => ErrorKind::Negative { what: "value" },
                MaterialError::BadIor => ErrorKind::IorBelowOne,
            };
            Fail::new(c.keyword, kind)
        })?;
        for (name, target, texture) in bindings.into_iter().flatten() {
            m.bind(TextureBinding {
                component: k,
                target,
                texture,
            })
            .map_err(|e| match e {
                BindError::TooMany => Fail::new(name.span, ErrorKind::TooManyTextures),
                // The syntax offers `texture` on lambert and mirror only, and the component exists.
                BindError::NoColor | BindError::NoComponent => {
                    Fail::new(name.span, ErrorKind::Expected("a component with a colour"))
                }
            })?;
        }
        Ok(())
    }

    /// Ends the material begun last (at its `}`) and stores it.
    pub(crate) fn end_material(&mut self) -> Checked<'src, ()> {
        let Some((head, m)) = self.material.take() else {
            return Ok(());
        };
        self.selecting = None;
        // `Object::material` is a u16.
        let capacity = self
            .materials
            .capacity()
            .min(self.names.capacity())
            .min(u16::MAX as usize + 1);
        let too_many = Fail::new(
            head.keyword,
            ErrorKind::TooMany {
                what: "materials",
                capacity,
            },
        );
        let index = self.materials.len();
        if index >= capacity {
            return Err(too_many);
        }
        self.materials.push(m).map_err(|_| too_many)?;
        self.names
            .insert(MaterialName {
                name: head.name.v,
                index: index as u16,
            })
            .map_err(|_| too_many)
    }

    fn shape(&mut self, n: ShapeNode<'src>) -> Checked<'src, ()> {
        let keys = n.kind.points();
        let mut p = [Vec3Tok {
            span: n.keyword,
            v: [0.0; 3],
        }; 3];
        for (k, key) in keys.iter().enumerate() {
            p[k] = required(n.points[k], n.keyword, key)?;
        }
        let radius = if n.kind.has_radius() {
            Some(required(n.radius, n.keyword, "radius")?)
        } else {
            None
        };
        let material = required(n.material, n.keyword, "material")?;
        let shape = shape::<R>(n.kind, n.keyword, p, radius, n.apex_radius)?;
        snell_core::check_limits(&shape).map_err(|e| Fail::new(n.keyword, ErrorKind::Limit(e)))?;
        let material = self
            .names
            .find(material.v)
            .ok_or(Fail::new(material.span, ErrorKind::UnknownMaterial))?;
        let capacity = self.objects.capacity();
        let object = self.objects.len() as u32;
        self.objects.push(Object { shape, material }).map_err(|_| {
            Fail::new(
                n.keyword,
                ErrorKind::TooMany {
                    what: "objects",
                    capacity,
                },
            )
        })?;
        if let Some(t) = n.uv {
            let mut uv = [(R::ZERO, R::ZERO); 3];
            for (k, slot) in uv.iter_mut().enumerate() {
                let at = |j: usize| word_of(t.span, j);
                let u = real::<R>(crate::syntax::Tok {
                    span: at(2 * k),
                    v: t.v[2 * k],
                })?;
                let v = real::<R>(crate::syntax::Tok {
                    span: at(2 * k + 1),
                    v: t.v[2 * k + 1],
                })?;
                *slot = (u, v);
            }
            let capacity = self.triangle_uvs.capacity();
            self.triangle_uvs
                .push(TriangleUv { object, uv })
                .map_err(|_| {
                    Fail::new(
                        t.span,
                        ErrorKind::TooMany {
                            what: "triangle uv entries",
                            capacity,
                        },
                    )
                })?;
        }
        Ok(())
    }

    /// Ends building: checks the camera against the image size and lends out the scene.
    pub(crate) fn finish(self, src: &'src str) -> Checked<'src, ParsedScene<'b, R>> {
        let (image_kw, width, height) =
            self.image
                .unwrap_or((&src[..0], DEFAULT_WIDTH, DEFAULT_HEIGHT));
        let (camera, camera_kw) = match &self.camera {
            Some(d) => (d.camera, d.node.keyword),
            None => (Camera::default(), &src[..0]),
        };
        // Checked when the statement was read; only the image size and the sample grid are new. Kept
        // as the final guarantee that a parsed scene produces camera rays.
        let settings = self.settings.unwrap_or_default();
        let (per_pixel, points) = settings.antialias.grid();
        let grid_at = match self.samples_at {
            Some(at) if per_pixel > 1 => at,
            _ => image_kw,
        };
        camera
            .grid_rays(width, height, per_pixel, points)
            .map_err(|e| match e {
                CameraError::GridTooFine { max_positions } => Fail::new(
                    grid_at,
                    ErrorKind::GridTooFine {
                        ty: R::NAME,
                        max_positions,
                    },
                ),
                CameraError::EmptyImage => Fail::new(
                    image_kw,
                    ErrorKind::IntegerRange {
                        min: 1,
                        max: MAX_IMAGE_SIDE,
                    },
                ),
                CameraError::NoDirection => Fail::new(camera_kw, ErrorKind::CameraDirection),
                CameraError::BadUp => Fail::new(camera_kw, ErrorKind::CameraUp),
                CameraError::BadFov => Fail::new(camera_kw, ErrorKind::BadFov),
            })?;
        let mut scene = Scene::new(
            self.objects.into_slice(),
            self.materials.into_slice(),
            self.lights.into_slice(),
        );
        scene.camera = camera;
        scene.background = self.background.unwrap_or(Rgb::BLACK);
        scene.sky = self.sky;
        scene.ambient = self.ambient.unwrap_or(Rgb::BLACK);
        scene.outside_ior = self.outside_ior.unwrap_or(R::ONE);
        scene.settings = settings;
        scene.textures = self.textures.into_slice();
        scene.triangle_uvs = self.triangle_uvs.into_slice();
        Ok(ParsedScene {
            scene,
            width,
            height,
            material_names: self.names.into_slice(),
            texture_names: self.texture_names.into_slice(),
        })
    }
}

/// `camera { ... }`: every key has the default of [`Camera::default`].
fn camera<'s, R: Real>(n: CameraNode<'s>) -> Checked<'s, CameraDef<'s, R>> {
    let d = Camera::<R>::default();
    let eye = n.eye.map_or(Ok(d.eye), vector::<R>)?;
    let look_at = n.look_at.map_or(Ok(d.look_at), vector::<R>)?;
    let up = n.up.map_or(Ok(d.up), |t| direction::<R>(t, "up"))?;
    let fov = match n.fov {
        Some(t) => {
            let deg = real::<R>(t)?;
            if !(deg > R::ZERO && deg < R::from_f64(180.0)) {
                return Err(Fail::new(t.span, ErrorKind::BadFov));
            }
            FieldOfView::Vertical(deg)
        }
        None => d.fov,
    };
    let camera = Camera {
        eye,
        look_at,
        up,
        fov,
    };
    // The failures of `rays` but the image size depend on the camera alone: check them here.
    if let Err(e) = camera.rays(1, 1) {
        let at = |t: Option<Vec3Tok<'s>>| t.map_or(n.keyword, |t| t.span);
        return Err(match e {
            CameraError::NoDirection => {
                Fail::new(at(n.look_at.or(n.eye)), ErrorKind::CameraDirection)
            }
            CameraError::BadUp => Fail::new(at(n.up), ErrorKind::CameraUp),
            CameraError::BadFov => {
                Fail::new(n.fov.map_or(n.keyword, |t| t.span), ErrorKind::BadFov)
            }
            // A 1 x 1 image has neither.
            CameraError::EmptyImage | CameraError::GridTooFine { .. } => {
                Fail::new(n.keyword, ErrorKind::CameraDirection)
            }
        });
    }
    Ok(CameraDef { camera, node: n })
}

/// `render { ... }`: every key has the default of [`RenderSettings::default`].
fn settings<'s, R: Real>(n: RenderNode<'s>) -> Checked<'s, RenderSettings<R>> {
    let d = RenderSettings::<R>::default();
    Ok(RenderSettings {
        max_depth: match n.max_depth {
            Some(t) => int_in(t, 0, u8::MAX as u32)? as u8,
            None => d.max_depth,
        },
        min_contribution: n.min_contribution.map_or(Ok(d.min_contribution), |t| {
            non_negative::<R>(t, "min_contribution")
        })?,
        fresnel: n.fresnel.map_or(d.fresnel, |t| t.v),
        antialias: antialias::<R>(&n)?,
    })
}

/// The number of samples adaptive antialiasing subdivides into when `samples` is not given: 4 x 4
/// squares per pixel at the finest.
pub(crate) const DEFAULT_ADAPTIVE_SAMPLES: u32 = 16;

/// `samples`, `antialias` and `contrast` of `render { ... }`.
fn antialias<'s, R: Real>(n: &RenderNode<'s>) -> Checked<'s, Antialias<R>> {
    if !cfg!(feature = "antialias") {
        // `antialias` and `contrast` were refused when read: only `samples 1` is left.
        return match n.samples {
            Some(t) if t.v != 1 => Err(Fail::new(
                t.span,
                ErrorKind::Disabled(BuildFeature::Antialias),
            )),
            _ => Ok(Antialias::ONE_SAMPLE),
        };
    }
    let kind = n.antialias.map_or(AntialiasKind::Stratified, |t| t.v);
    let samples = |default: u32| match n.samples {
        Some(t) => (t.span, u32::try_from(t.v).unwrap_or(u32::MAX)),
        None => (n.keyword, default),
    };
    match kind {
        AntialiasKind::Stratified => {
            if let Some(c) = n.contrast {
                return Err(Fail::new(c.span, ErrorKind::ContrastNeedsAdaptive));
            }
            let (at, count) = samples(1);
            Antialias::stratified(count).map_err(|e| Fail::new(at, samples_error(e)))
        }
        AntialiasKind::Adaptive => {
            let contrast = n.contrast.map_or(Ok(R::from_f64(DEFAULT_CONTRAST)), |t| {
                non_negative::<R>(t, "contrast")
            })?;
            let (at, count) = samples(DEFAULT_ADAPTIVE_SAMPLES);
            Antialias::adaptive(count, contrast).map_err(|e| match e {
                // Adaptive sampling at any count needs the feature: at the word `adaptive`.
                AntialiasError::Disabled => {
                    Fail::new(n.antialias.map_or(at, |t| t.span), samples_error(e))
                }
                _ => Fail::new(at, samples_error(e)),
            })
        }
    }
}

/// The error of a refused sampling setting: [`ErrorKind::Disabled`] for a build without antialiasing.
fn samples_error(e: AntialiasError) -> ErrorKind {
    match e {
        AntialiasError::Disabled => ErrorKind::Disabled(BuildFeature::Antialias),
        e => ErrorKind::Samples(e),
    }
}

/// A lobe's colour: required, but 1 (the texture's colour as is) when a texture gives it.
fn textured_color<'s, R: Real>(c: &ComponentNode<'s>) -> Checked<'s, Rgb<R>> {
    match (c.color, c.texture) {
        (Some(t), _) => color(t, "color"),
        (None, Some(_)) => Ok(Rgb::WHITE),
        (None, None) => Err(Fail::new(c.keyword, ErrorKind::MissingKey { key: "color" })),
    }
}

/// One component of a material.
fn component<'s, R: Real>(c: &ComponentNode<'s>) -> Checked<'s, Component<R>> {
    let weight = c
        .weight
        .map_or(Ok(R::ONE), |t| non_negative::<R>(t, c.kind.weight_key()))?;
    let lobe = match c.kind {
        LobeKind::Lambert => Lobe::Lambert {
            color: textured_color::<R>(c)?,
            ka: c.ka.map_or(Ok(R::ONE), |t| non_negative::<R>(t, "ka"))?,
        },
        LobeKind::Highlight => Lobe::Highlight {
            exponent: non_negative::<R>(required(c.exponent, c.keyword, "exponent")?, "exponent")?,
        },
        LobeKind::Mirror => Lobe::Mirror {
            color: textured_color::<R>(c)?,
        },
        LobeKind::Dielectric => {
            let absorption = match c.absorption {
                Some(t) => {
                    let a = color::<R>(t, "absorption")?;
                    if let Some(k) = [a.r, a.g, a.b].iter().position(|&c| c > R::ONE) {
                        return Err(Fail::new(
                            word_of(t.span, k),
                            ErrorKind::AboveOne { what: "absorption" },
                        ));
                    }
                    a
                }
                None => Rgb::splat(R::ONE),
            };
            Lobe::Dielectric(Dielectric {
                ior: ior::<R>(required(c.ior, c.keyword, "ior")?)?,
                absorption,
                priority: match c.priority {
                    Some(t) => int_in(t, 0, u8::MAX as u32)? as u8,
                    None => 0,
                },
            })
        }
    };
    Ok(Component { weight, lobe })
}

/// One shape, from its vectors (in [`ShapeKind::points`] order) and radius.
fn shape<'s, R: Real>(
    kind: ShapeKind,
    keyword: &'s str,
    p: [Vec3Tok<'s>; 3],
    radius: Option<Num<'s>>,
    apex_radius: Option<Num<'s>>,
) -> Checked<'s, Shape<R>> {
    if kind == ShapeKind::Cone {
        return cone::<R>(keyword, p[0], radius, p[1], apex_radius);
    }
    let radius = match radius {
        Some(t) => Some((t, positive::<R>(t, "radius")?)),
        None => None,
    };
    let r = radius.map_or(R::ZERO, |(_, r)| r);
    let r_span = radius.map_or(keyword, |(t, _)| t.span);
    let degenerate = |at, why| move |_| Fail::new(at, ErrorKind::Degenerate { why });
    match kind {
        ShapeKind::Sphere => Shape::sphere(vector(p[0])?, r).map_err(degenerate(
            r_span,
            "sphere radius too small for the numeric type",
        )),
        ShapeKind::Plane => Shape::plane(vector(p[0])?, direction(p[1], "normal")?).map_err(
            degenerate(p[1].span, "plane normal too small for the numeric type"),
        ),
        ShapeKind::Triangle => Shape::triangle(vector(p[0])?, vector(p[1])?, vector(p[2])?)
            .map_err(degenerate(
                keyword,
                "triangle corners are collinear (zero area)",
            )),
        ShapeKind::Parallelogram => {
            Shape::parallelogram(vector(p[0])?, direction(p[1], "u")?, direction(p[2], "v")?)
                .map_err(degenerate(
                    p[2].span,
                    "parallelogram edges u and v are parallel (zero area)",
                ))
        }
        ShapeKind::Disk => Shape::disk(vector(p[0])?, direction(p[1], "normal")?, r).map_err(
            degenerate(r_span, "disk radius too small for the numeric type"),
        ),
        ShapeKind::Box => Shape::aabox(vector(p[0])?, vector(p[1])?).map_err(degenerate(
            p[1].span,
            "box is flat (min and max share a coordinate)",
        )),
        ShapeKind::Cylinder | ShapeKind::Cone => {
            let (base, apex) = (vector(p[0])?, vector(p[1])?);
            open_cone(keyword, base, r, p[1], apex, r)
        }
    }
}

/// `cone { ... }`: radii at least 0 (`apex_radius` 0 when left out), not both 0.
fn cone<'s, R: Real>(
    keyword: &'s str,
    base: Vec3Tok<'s>,
    radius: Option<Num<'s>>,
    apex: Vec3Tok<'s>,
    apex_radius: Option<Num<'s>>,
) -> Checked<'s, Shape<R>> {
    let radius = required(radius, keyword, "radius")?;
    let r0 = non_negative::<R>(radius, "radius")?;
    let r1 = match apex_radius {
        Some(t) => non_negative::<R>(t, "apex_radius")?,
        None => R::ZERO,
    };
    if r0 == R::ZERO && r1 == R::ZERO {
        return Err(Fail::new(
            apex_radius.map_or(radius.span, |t| t.span),
            ErrorKind::Degenerate {
                why: "cone radius and apex_radius are both zero",
            },
        ));
    }
    open_cone(keyword, vector(base)?, r0, apex, vector(apex)?, r1)
}

/// An open cone or cylinder from validated radii; the remaining failures are about its axis.
pub(crate) fn open_cone<'s, R: Real>(
    keyword: &'s str,
    base: Vec3<R>,
    r0: R,
    apex_tok: Vec3Tok<'s>,
    apex: Vec3<R>,
    r1: R,
) -> Checked<'s, Shape<R>> {
    Shape::cone(base, r0, apex, r1).map_err(|_| {
        let why = if apex == base {
            "base and apex are the same point"
        } else {
            "cone too small or too large for the numeric type"
        };
        let at = if apex == base { apex_tok.span } else { keyword };
        Fail::new(at, ErrorKind::Degenerate { why })
    })
}
