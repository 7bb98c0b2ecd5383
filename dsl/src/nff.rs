//! The NFF reader: Eric Haines' Neutral File Format, the format of the Standard Procedural Databases
//! (SPD), into a [`Scene`] in lent storage. See `docs/nff.md` for the format as Snell reads it and how
//! its entities map to Snell's shapes, materials and lights.
//!
//! The file is read as a stream of whitespace-separated tokens, as SPD's own reader does: where line
//! breaks fall does not matter (SPD writes a `c` on one line), and entities may come in any order.
//! Each entity is read into a small node (its keyword and numbers, each with its source text), then
//! validated into the scene; every error names the offending token.

use snell_core::polygon::{newell_normal, triangulate, PolygonError};
use snell_core::{
    BuildFeature, Camera, CameraError, Component, Dielectric, FieldOfView, Light, Lobe, Material,
    MaterialError, Object, Pool, Real, RenderSettings, Rgb, Scene, Shape, Vec3,
};

use crate::build::{
    color, direction, int_in, ior, non_negative, real, required, vector, Checked, MAX_IMAGE_SIDE,
};
use crate::error::{ErrorKind, Fail, ParseError};
use crate::lex;
use crate::syntax::{Int, Num, Vec3Tok};

/// The ambient light of an NFF scene, white of this radiance: NFF has no ambient term, and a little
/// keeps the shadowed sides of objects from being pure black (see `docs/nff.md`). Every diffuse
/// material has `ka` 1, so the ambient term of a surface is `0.1 * colour`.
pub const NFF_AMBIENT: f64 = 0.1;

/// `Shine` at or above this means "no highlight" (SPD writes `100000` for matte surfaces).
pub const NFF_NO_HIGHLIGHT: f64 = 100_000.0;

/// The most vertices a `p` or `pp` may have; a larger count is an error at the count. Ear clipping costs
/// `O(n^2)` for a simple polygon of `n` vertices and up to `O(n^3)` for a self-intersecting one, so without
/// a bound one polygon of a 10 MB file (a million vertices) would take hours to read. With it, reading
/// stays linear in the input (see `docs/reliability.md`). The SPD's largest polygons have 144 vertices
/// (gears).
pub const NFF_MAX_POLYGON_VERTICES: usize = 256;

/// How much storage an NFF scene needs: upper bounds from a linear scan of the tokens (see
/// [`nff_capacities`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NffCapacities {
    /// Objects: one per `s` and `c`, `n - 2` per `p` or `pp` of `n` vertices (also the length of
    /// [`NffBuffers::primitive_of`]).
    pub objects: usize,
    /// Materials: one per `f`.
    pub materials: usize,
    /// Lights: one per `l`.
    pub lights: usize,
    /// The largest vertex count of a `p` or `pp`: the length of the scratch slices.
    pub max_polygon_vertices: usize,
}

/// Counts what `src` needs, without parsing it: for every file that [`parse_nff`] accepts, storage of
/// these sizes never runs out. The scan is linear in the length of `src`, and so are the bounds: a
/// polygon's vertex count is capped by the text left to hold its vertices (6 bytes a vertex for `p`,
/// 12 for `pp`) and by [`NFF_MAX_POLYGON_VERTICES`], so a file claiming `p 4000000000` cannot make a
/// host allocate more than the file's size warrants.
///
/// # Examples
/// ```
/// let caps = snell_dsl::nff_capacities("f 1 1 1 1 0 100000 0 0\np 4 0 0 0 1 0 0 1 1 0 0 1 0\n");
/// assert_eq!(
///     caps,
///     snell_dsl::NffCapacities { objects: 2, materials: 1, lights: 0, max_polygon_vertices: 4 }
/// );
/// ```
pub fn nff_capacities(src: &str) -> NffCapacities {
    let mut caps = NffCapacities::default();
    let mut t = Tokens::new(src);
    loop {
        match t.next() {
            "" => break,
            "s" | "c" => caps.objects += 1,
            "f" => caps.materials += 1,
            "l" => caps.lights += 1,
            kw @ ("p" | "pp") => {
                let Some(n) = lex::integer_value(t.next()) else {
                    continue;
                };
                // Each vertex is 3 (or 6) numbers, each at least one character after a separator.
                let per_vertex = if kw == "p" { 6 } else { 12 };
                let room = (src.len() - t.pos) / per_vertex;
                let n = usize::try_from(n)
                    .unwrap_or(usize::MAX)
                    .min(room)
                    .min(NFF_MAX_POLYGON_VERTICES);
                caps.objects += n.saturating_sub(2);
                caps.max_polygon_vertices = caps.max_polygon_vertices.max(n);
            }
            _ => {}
        }
    }
    caps
}

/// The storage an NFF scene is parsed into. Each pool's capacity is a limit: a file with more is an error
/// ([`ErrorKind::TooMany`]) at the entity that does not fit. The slots' current values are unused (fill
/// them with `Default::default()`).
#[derive(Debug)]
pub struct NffBuffers<'b, R> {
    /// Shapes with their material index.
    pub objects: Pool<'b, Object<R>>,
    /// Materials (one per `f` that some object uses; an `f` equal to the one before it adds none).
    pub materials: Pool<'b, Material<R>>,
    /// Point lights.
    pub lights: Pool<'b, Light<R>>,
    /// For each object, the index of the NFF primitive (`s`, `c`, `p`, `pp` in file order, from 0) it
    /// came from: a polygon gives several triangles. As long as `objects`, or empty not to record it.
    pub primitive_of: Pool<'b, u32>,
    /// The vertices of the polygon being read: a polygon of more vertices than this (or than
    /// `index_scratch`) is an error.
    pub vertex_scratch: &'b mut [Vec3<R>],
    /// The vertex normals of the `pp` being read: a `pp` of more vertices than this is an error (may be
    /// empty when the file has no `pp`).
    pub normal_scratch: &'b mut [Vec3<R>],
    /// Working space of the triangulation ([`snell_core::polygon::triangulate`]).
    pub index_scratch: &'b mut [u32],
}

impl<'b, R> NffBuffers<'b, R> {
    /// Pools and scratch over the given storage: sized by [`nff_capacities`], `objects.len()` and
    /// `primitive_of.len()` are `objects`, the three scratch slices `max_polygon_vertices`.
    pub fn new(
        objects: &'b mut [Object<R>],
        materials: &'b mut [Material<R>],
        lights: &'b mut [Light<R>],
        primitive_of: &'b mut [u32],
        vertex_scratch: &'b mut [Vec3<R>],
        normal_scratch: &'b mut [Vec3<R>],
        index_scratch: &'b mut [u32],
    ) -> Self {
        Self {
            objects: Pool::new(objects),
            materials: Pool::new(materials),
            lights: Pool::new(lights),
            primitive_of: Pool::new(primitive_of),
            vertex_scratch,
            normal_scratch,
            index_scratch,
        }
    }
}

/// A parsed NFF scene.
#[derive(Clone, Copy, Debug)]
pub struct ParsedNff<'b, R> {
    /// The scene, over the storage that was lent. It passes [`snell_core::Renderer::new`] and its camera
    /// (NFF's, [`FieldOfView::NffCenters`]) produces rays for any image size.
    pub scene: Scene<'b, R>,
    /// Image width from the view's `resolution`.
    pub width: u32,
    /// Image height from the view's `resolution`.
    pub height: u32,
    /// Entry `i` is the index of the NFF primitive object `i` came from (empty if not recorded).
    pub primitive_of: &'b [u32],
    /// The number of NFF primitives (`s`, `c`, `p`, `pp`) in the file.
    pub primitives: usize,
    /// Primitives that gave no object: polygons without area (collinear or coincident vertices), which
    /// are invisible and are skipped (see `docs/nff.md`).
    pub skipped: usize,
}

/// Parses an NFF scene from `src` into `buffers`.
///
/// Linear in the length of the input: ear clipping costs up to `O(n^3)` for a polygon of `n` vertices,
/// and `n` is at most [`NFF_MAX_POLYGON_VERTICES`]; never panics and allocates nothing.
///
/// # Examples
/// ```
/// use snell_core::{Light, Material, Object, Renderer, Vec3};
/// use snell_dsl::{nff_capacities, parse_nff, NffBuffers};
///
/// let src = "v\nfrom 0 -5 1\nat 0 0 0\nup 0 0 1\nangle 40\nhither 1\nresolution 64 48\n\
///            l 3 -4 5\nf 1 0.2 0.2 0.7 0.3 30 0 1\ns 0 0 0 1\n";
/// let caps = nff_capacities(src);
/// let mut objects = vec![Object::default(); caps.objects];
/// let mut materials = vec![Material::default(); caps.materials];
/// let mut lights = vec![Light::default(); caps.lights];
/// let mut primitive_of = vec![0; caps.objects];
/// let mut vertices = vec![Vec3::ZERO; caps.max_polygon_vertices];
/// let mut normals = vec![Vec3::ZERO; caps.max_polygon_vertices];
/// let mut indices = vec![0; caps.max_polygon_vertices];
/// let buffers = NffBuffers::new(
///     &mut objects, &mut materials, &mut lights, &mut primitive_of,
///     &mut vertices, &mut normals, &mut indices,
/// );
/// let parsed = parse_nff::<f32>(src, buffers).unwrap();
/// assert_eq!((parsed.width, parsed.height, parsed.primitives), (64, 48, 1));
/// let renderer: Renderer<f32> = Renderer::new(&parsed.scene).unwrap();
/// assert!(renderer.camera_rays(parsed.width, parsed.height).is_ok());
/// ```
///
/// # Errors
/// The first syntax or validation error, located at the offending token; print it with
/// [`ParseError::report`].
pub fn parse_nff<'src, 'b, R: Real>(
    src: &'src str,
    buffers: NffBuffers<'b, R>,
) -> Result<ParsedNff<'b, R>, ParseError<'src>> {
    parse(src, buffers).map_err(|e| e.locate(src))
}

/// The parser proper, with crate-internal errors.
fn parse<'src, 'b, R: Real>(
    src: &'src str,
    buffers: NffBuffers<'b, R>,
) -> Checked<'src, ParsedNff<'b, R>> {
    let mut t = Tokens::new(src);
    let mut b = Builder::new(buffers);
    loop {
        let keyword = t.next();
        match keyword {
            "" => break,
            "v" => b.view(view(keyword, &mut t)?)?,
            "b" => {
                let c = color(t.vec3()?, "background colour")?;
                if b.background.replace((keyword, c)).is_some() {
                    return Err(Fail::new(keyword, ErrorKind::DuplicateStatement));
                }
            }
            "l" => b.light(light(keyword, &mut t)?)?,
            "f" => b.fill(fill(keyword, &mut t)?)?,
            "s" => {
                let (center, radius) = (t.vec3()?, t.number()?);
                b.sphere(keyword, center, radius)?;
            }
            "c" => {
                let (base, r0, apex, r1) = (t.vec3()?, t.number()?, t.vec3()?, t.number()?);
                b.cone(keyword, base, r0, apex, r1)?;
            }
            "p" => b.polygon(keyword, false, &mut t)?,
            "pp" => b.polygon(keyword, true, &mut t)?,
            _ => return Err(Fail::new(keyword, ErrorKind::Expected(ENTITIES))),
        }
    }
    b.finish(&src[src.len()..])
}

/// The entity keywords, for errors.
const ENTITIES: &str = "an NFF entity (v, b, l, f, c, s, p, pp)";

/// True for the words that start an entity.
fn is_entity(w: &str) -> bool {
    matches!(w, "v" | "b" | "l" | "f" | "c" | "s" | "p" | "pp")
}

/// The token stream: words separated by whitespace and `#` comments (to the end of the line). The word
/// boundaries are those of `.snl` ([`lex::is_delimiter`]), so `{` and `}` are tokens of their own
/// (and never valid in NFF).
#[derive(Clone, Copy, Debug)]
struct Tokens<'s> {
    src: &'s str,
    /// Byte offset of the rest of the input.
    pos: usize,
    /// Byte offset just after the last token read.
    last_end: usize,
}

impl<'s> Tokens<'s> {
    fn new(src: &'s str) -> Self {
        // A byte-order mark, as some editors write, is not part of the text.
        let pos = if src.starts_with('\u{feff}') { 3 } else { 0 };
        Self {
            src,
            pos,
            last_end: pos,
        }
    }

    /// Skips whitespace and comments: the rest starts with a token, or is empty.
    fn skip(&mut self) {
        loop {
            let rest = &self.src[self.pos..];
            let trimmed = rest.trim_start();
            self.pos += rest.len() - trimmed.len();
            if !trimmed.starts_with('#') {
                return;
            }
            self.pos += trimmed.find('\n').unwrap_or(trimmed.len());
        }
    }

    /// The byte offset of the next token.
    fn mark(&mut self) -> usize {
        self.skip();
        self.pos
    }

    /// The next token: a word, or `{` or `}` alone; the empty slice at the end of the input.
    fn next(&mut self) -> &'s str {
        self.skip();
        let rest = &self.src[self.pos..];
        let len = match rest.find(lex::is_delimiter) {
            // Only a brace can be a delimiter here: whitespace and comments were skipped.
            Some(0) => rest.chars().next().map_or(0, char::len_utf8),
            Some(n) => n,
            None => rest.len(),
        };
        let token = &rest[..len];
        self.pos += len;
        self.last_end = self.pos;
        token
    }

    /// The next token, without consuming it.
    fn peek(&self) -> &'s str {
        let mut t = *self;
        t.next()
    }

    /// The text from `start` (a [`Tokens::mark`]) to the end of the last token read.
    fn since(&self, start: usize) -> &'s str {
        &self.src[start..self.last_end.max(start)]
    }

    /// A number (`1`, `-0`, `1.11022e-16`).
    fn number(&mut self) -> Checked<'s, Num<'s>> {
        let w = self.next();
        match lex::number_value(w) {
            Ok(v) => Ok(Num { span: w, v }),
            Err(kind) => Err(Fail::new(w, kind)),
        }
    }

    /// Three numbers.
    fn vec3(&mut self) -> Checked<'s, Vec3Tok<'s>> {
        let start = self.mark();
        let (x, y, z) = (self.number()?, self.number()?, self.number()?);
        Ok(Vec3Tok {
            span: self.since(start),
            v: [x.v, y.v, z.v],
        })
    }

    /// A non-negative integer, `what` naming it for errors.
    fn integer(&mut self, what: &'static str) -> Checked<'s, Int<'s>> {
        let w = self.next();
        match lex::integer_value(w) {
            Some(v) => Ok(Int { span: w, v }),
            None => Err(Fail::new(w, ErrorKind::Expected(what))),
        }
    }
}

/// `v from V at V up V angle A hither H resolution W H`.
#[derive(Clone, Copy, Debug)]
struct ViewNode<'s> {
    keyword: &'s str,
    from: Option<Vec3Tok<'s>>,
    at: Option<Vec3Tok<'s>>,
    up: Option<Vec3Tok<'s>>,
    angle: Option<Num<'s>>,
    resolution: Option<(Int<'s>, Int<'s>)>,
}

/// What may follow the keys of a `v`.
const VIEW_KEYS: &str = "a key of v (from, at, up, angle, hither, resolution) or an NFF entity";

/// `v` and its keys (after the keyword), in any order, each at most once; `hither` is read and ignored.
fn view<'s>(keyword: &'s str, t: &mut Tokens<'s>) -> Checked<'s, ViewNode<'s>> {
    let mut n = ViewNode {
        keyword,
        from: None,
        at: None,
        up: None,
        angle: None,
        resolution: None,
    };
    let mut hither = None;
    loop {
        let key = t.peek();
        let seen = match key {
            "from" => n.from.is_some(),
            "at" => n.at.is_some(),
            "up" => n.up.is_some(),
            "angle" => n.angle.is_some(),
            "hither" => hither.is_some(),
            "resolution" => n.resolution.is_some(),
            "" => break,
            _ if is_entity(key) => break,
            _ => return Err(Fail::new(key, ErrorKind::Expected(VIEW_KEYS))),
        };
        if seen {
            return Err(Fail::new(key, ErrorKind::DuplicateKey));
        }
        t.next();
        match key {
            "from" => n.from = Some(t.vec3()?),
            "at" => n.at = Some(t.vec3()?),
            "up" => n.up = Some(t.vec3()?),
            "angle" => n.angle = Some(t.number()?),
            "hither" => hither = Some(t.number()?),
            _ => n.resolution = Some((t.integer("an integer")?, t.integer("an integer")?)),
        }
    }
    Ok(n)
}

/// `l X Y Z [R G B]`.
#[derive(Clone, Copy, Debug)]
struct LightNode<'s> {
    keyword: &'s str,
    position: Vec3Tok<'s>,
    color: Option<Vec3Tok<'s>>,
}

/// `l X Y Z [R G B]` (after the keyword): the colour is there unless an entity or the end follows.
fn light<'s>(keyword: &'s str, t: &mut Tokens<'s>) -> Checked<'s, LightNode<'s>> {
    let position = t.vec3()?;
    let next = t.peek();
    let color = if next.is_empty() || is_entity(next) {
        None
    } else {
        Some(t.vec3()?)
    };
    Ok(LightNode {
        keyword,
        position,
        color,
    })
}

/// `f R G B Kd Ks Shine T ior`.
#[derive(Clone, Copy, Debug)]
struct FillNode<'s> {
    keyword: &'s str,
    color: Vec3Tok<'s>,
    kd: Num<'s>,
    ks: Num<'s>,
    shine: Num<'s>,
    t: Num<'s>,
    ior: Num<'s>,
}

impl FillNode<'_> {
    /// The eight numbers, to compare with the `f` before.
    fn values(&self) -> [f64; 8] {
        let [r, g, b] = self.color.v;
        [
            r,
            g,
            b,
            self.kd.v,
            self.ks.v,
            self.shine.v,
            self.t.v,
            self.ior.v,
        ]
    }
}

/// `f R G B Kd Ks Shine T ior` (after the keyword).
fn fill<'s>(keyword: &'s str, t: &mut Tokens<'s>) -> Checked<'s, FillNode<'s>> {
    Ok(FillNode {
        keyword,
        color: t.vec3()?,
        kd: t.number()?,
        ks: t.number()?,
        shine: t.number()?,
        t: t.number()?,
        ior: t.number()?,
    })
}

/// The material of the last `f`, stored when the first object uses it.
struct Fill<'s, R> {
    keyword: &'s str,
    values: [f64; 8],
    material: Material<R>,
    index: Option<u16>,
}

/// The scene being built.
struct Builder<'b, 's, R> {
    objects: Pool<'b, Object<R>>,
    materials: Pool<'b, Material<R>>,
    lights: Pool<'b, Light<R>>,
    primitive_of: Pool<'b, u32>,
    vertices: &'b mut [Vec3<R>],
    normals: &'b mut [Vec3<R>],
    indices: &'b mut [u32],
    camera: Option<(&'s str, Camera<R>, u32, u32)>,
    background: Option<(&'s str, Rgb<R>)>,
    fill: Option<Fill<'s, R>>,
    /// The indices of the last [`RECENT_MATERIALS`] materials stored, oldest overwritten first.
    recent: [u16; RECENT_MATERIALS],
    /// How many materials have been stored in `recent` (it wraps).
    recent_count: usize,
    primitives: usize,
    skipped: usize,
}

/// How many of the last stored materials an `f` is compared with before it is stored as a new one.
///
/// SPD generators cycle through a few materials: `lattice` writes four `f` in turn for every lattice
/// point (a sphere, then a cylinder along each axis), `rings` six ring colours, so comparing with the
/// previous `f` alone stored one material per `f`, and `lattice -s 25` (68,277 `f`, four distinct) ran
/// out of `Object::material`'s 65,536 indices. Eight covers every SPD generator's cycle and keeps the
/// cost of an `f` constant (at most eight comparisons, made once, when its first object needs it).
const RECENT_MATERIALS: usize = 8;

impl<'b, 's, R: Real> Builder<'b, 's, R> {
    fn new(buffers: NffBuffers<'b, R>) -> Self {
        Self {
            objects: buffers.objects,
            materials: buffers.materials,
            lights: buffers.lights,
            primitive_of: buffers.primitive_of,
            vertices: buffers.vertex_scratch,
            normals: buffers.normal_scratch,
            indices: buffers.index_scratch,
            camera: None,
            background: None,
            fill: None,
            recent: [0; RECENT_MATERIALS],
            recent_count: 0,
            primitives: 0,
            skipped: 0,
        }
    }

    /// The view: NFF's camera and the default image size.
    fn view(&mut self, n: ViewNode<'s>) -> Checked<'s, ()> {
        if self.camera.is_some() {
            return Err(Fail::new(n.keyword, ErrorKind::DuplicateStatement));
        }
        let from = required(n.from, n.keyword, "from")?;
        let at = required(n.at, n.keyword, "at")?;
        let up = required(n.up, n.keyword, "up")?;
        let angle = required(n.angle, n.keyword, "angle")?;
        let (w, h) = required(n.resolution, n.keyword, "resolution")?;
        let deg = real::<R>(angle)?;
        if !(deg > R::ZERO && deg < R::from_f64(180.0)) {
            return Err(Fail::new(angle.span, ErrorKind::BadFov));
        }
        let camera = Camera {
            eye: vector::<R>(from)?,
            look_at: vector::<R>(at)?,
            up: direction::<R>(up, "up")?,
            fov: FieldOfView::NffCenters(deg),
        };
        let (width, height) = (int_in(w, 1, MAX_IMAGE_SIDE)?, int_in(h, 1, MAX_IMAGE_SIDE)?);
        camera.rays(width, height).map_err(|e| match e {
            CameraError::NoDirection => Fail::new(at.span, ErrorKind::CameraDirection),
            CameraError::BadUp => Fail::new(up.span, ErrorKind::CameraUp),
            CameraError::BadFov => Fail::new(angle.span, ErrorKind::BadFov),
            CameraError::GridTooFine { max_positions } => Fail::new(
                w.span,
                ErrorKind::GridTooFine {
                    ty: R::NAME,
                    max_positions,
                },
            ),
            CameraError::EmptyImage => Fail::new(
                w.span,
                ErrorKind::IntegerRange {
                    min: 1,
                    max: MAX_IMAGE_SIDE,
                },
            ),
        })?;
        self.camera = Some((n.keyword, camera, width, height));
        Ok(())
    }

    /// A light, for now of intensity equal to its colour (white by default); scaled at the end.
    fn light(&mut self, n: LightNode<'s>) -> Checked<'s, ()> {
        let position = vector::<R>(n.position)?;
        let intensity = match n.color {
            Some(c) => color::<R>(c, "light colour")?,
            None => Rgb::WHITE,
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

    /// An `f`: the material of the objects that follow. Equal to the `f` before, it changes nothing.
    fn fill(&mut self, n: FillNode<'s>) -> Checked<'s, ()> {
        let values = n.values();
        if self.fill.as_ref().is_some_and(|f| f.values == values) {
            return Ok(());
        }
        self.fill = Some(Fill {
            keyword: n.keyword,
            values,
            material: material::<R>(&n)?,
            index: None,
        });
        Ok(())
    }

    /// The index of the current material for an object of `keyword`, stored on first use.
    fn material(&mut self, keyword: &'s str) -> Checked<'s, u16> {
        let Some(f) = &mut self.fill else {
            return Err(Fail::new(keyword, ErrorKind::NoMaterial));
        };
        if let Some(i) = f.index {
            return Ok(i);
        }
        // The same material as one of the last few stored (SPD cycles through a few): share it.
        let stored = self.materials.as_slice();
        let recent = &self.recent[..self.recent_count.min(RECENT_MATERIALS)];
        if let Some(&i) = recent.iter().find(|&&i| stored[i as usize] == f.material) {
            f.index = Some(i);
            return Ok(i);
        }
        // `Object::material` is a u16.
        let capacity = self.materials.capacity().min(u16::MAX as usize + 1);
        let index = self.materials.len();
        let too_many = Fail::new(
            f.keyword,
            ErrorKind::TooMany {
                what: "materials",
                capacity,
            },
        );
        if index >= capacity {
            return Err(too_many);
        }
        self.materials
            .push(f.material.clone())
            .map_err(|_| too_many)?;
        f.index = Some(index as u16);
        self.recent[self.recent_count % RECENT_MATERIALS] = index as u16;
        self.recent_count += 1;
        Ok(index as u16)
    }

    /// Counts a primitive and returns its index.
    fn primitive(&mut self, keyword: &'s str) -> Checked<'s, u32> {
        let i = u32::try_from(self.primitives).map_err(|_| {
            Fail::new(
                keyword,
                ErrorKind::TooMany {
                    what: "primitives",
                    capacity: u32::MAX as usize,
                },
            )
        })?;
        self.primitives += 1;
        Ok(i)
    }

    /// `s X Y Z R`: a negative radius (inside visible) is read as its absolute value.
    fn sphere(
        &mut self,
        keyword: &'s str,
        center: Vec3Tok<'s>,
        radius: Num<'s>,
    ) -> Checked<'s, ()> {
        let prim = self.primitive(keyword)?;
        let material = self.material(keyword)?;
        let r = real::<R>(radius)?.abs();
        let why = if r == R::ZERO {
            "sphere radius is zero"
        } else {
            "sphere radius too small for the numeric type"
        };
        let shape = Shape::sphere(vector::<R>(center)?, r)
            .map_err(|_| Fail::new(radius.span, ErrorKind::Degenerate { why }))?;
        push(
            &mut self.objects,
            &mut self.primitive_of,
            keyword,
            Object { shape, material },
            prim,
        )
    }

    /// `c BASE R0 APEX R1`: an open cone; both radii negative make the inside the visible side.
    fn cone(
        &mut self,
        keyword: &'s str,
        base: Vec3Tok<'s>,
        r0: Num<'s>,
        apex: Vec3Tok<'s>,
        r1: Num<'s>,
    ) -> Checked<'s, ()> {
        let prim = self.primitive(keyword)?;
        let material = self.material(keyword)?;
        let (a, b) = (real::<R>(r0)?, real::<R>(r1)?);
        let degenerate = |why| Err(Fail::new(r1.span, ErrorKind::Degenerate { why }));
        if (a < R::ZERO && b > R::ZERO) || (a > R::ZERO && b < R::ZERO) {
            return degenerate("cone radii have different signs (both negative: inside visible)");
        }
        if a == R::ZERO && b == R::ZERO {
            return degenerate("cone radii are both zero");
        }
        let shape =
            crate::build::open_cone(keyword, vector::<R>(base)?, a, apex, vector::<R>(apex)?, b)?;
        push(
            &mut self.objects,
            &mut self.primitive_of,
            keyword,
            Object { shape, material },
            prim,
        )
    }

    /// `p N V...` or `pp N (V N)...` (after the keyword): triangulated by ear clipping; a `pp`'s triangles
    /// interpolate its vertex normals.
    fn polygon(&mut self, keyword: &'s str, patch: bool, t: &mut Tokens<'s>) -> Checked<'s, ()> {
        let count = t.integer("a vertex count")?;
        let prim = self.primitive(keyword)?;
        if count.v < 3 {
            return Err(Fail::new(count.span, ErrorKind::TooFewVertices));
        }
        if count.v > NFF_MAX_POLYGON_VERTICES as u64 {
            return Err(Fail::new(
                count.span,
                ErrorKind::IntegerRange {
                    min: 3,
                    max: NFF_MAX_POLYGON_VERTICES as u32,
                },
            ));
        }
        let mut capacity = self.vertices.len().min(self.indices.len());
        if patch {
            capacity = capacity.min(self.normals.len());
        }
        let n = match usize::try_from(count.v) {
            Ok(n) if n <= capacity => n,
            _ => {
                // More vertices than the rest of the text can hold (each number takes a separator and
                // a digit): the file is cut short, which is the error to report, not the storage (sized
                // by `nff_capacities`, which caps the count the same way).
                let numbers: u64 = if patch { 6 } else { 3 };
                let room = (t.src.len() - t.pos) / 2;
                if count.v.saturating_mul(numbers) > room as u64 {
                    for _ in 0..=room {
                        t.number()?;
                    }
                }
                return Err(Fail::new(
                    count.span,
                    ErrorKind::TooMany {
                        what: "polygon vertices",
                        capacity,
                    },
                ));
            }
        };
        // Which side of the polygon its vertex normals are on is decided here, once, from the file's
        // values in f64: the winding's normal (Newell's, relative to the first vertex) against the sum
        // of the unit vertex normals. A hit's shading normal is then their interpolation as it comes,
        // never flipped per hit in `R`: where the file's normals lie in the polygon's plane (SPD
        // teapot's flat fins, with components like 4.5e-17 across it), a per-hit test of the side would
        // follow those components in f64 and their rounding to 0 in fixed point.
        let mut first = [0f64; 3];
        let mut prev = [0f64; 3];
        let mut winding = [0f64; 3];
        let mut normal_sum = [0f64; 3];
        for i in 0..n {
            let v = t.vec3()?;
            let p = v.v;
            self.vertices[i] = vector::<R>(v)?;
            if patch {
                if i == 0 {
                    first = p;
                } else {
                    newell_step(&mut winding, first, prev, p);
                }
                prev = p;
                let nv = t.vec3()?;
                let length = libm::sqrt(nv.v[0] * nv.v[0] + nv.v[1] * nv.v[1] + nv.v[2] * nv.v[2]);
                if length > 0.0 && length.is_finite() {
                    for (sum, c) in normal_sum.iter_mut().zip(nv.v) {
                        *sum += c / length;
                    }
                }
                self.normals[i] = vector::<R>(nv)?;
            }
        }
        newell_step(&mut winding, first, prev, first);
        let material = self.material(keyword)?;
        let vertices = &self.vertices[..n];
        let normals = &mut self.normals[..if patch { n } else { 0 }];
        // Flipped before zero normals are filled in: the polygon's normal that replaces them is on the
        // winding's side already.
        let side: f64 = (0..3).map(|k| winding[k] * normal_sum[k]).sum();
        if side < 0.0 {
            for nv in normals.iter_mut() {
                *nv = -*nv;
            }
        }
        // A zero vertex normal has no direction to interpolate: it is replaced by the polygon's.
        if let Some(face) = newell_normal(vertices).try_normalize() {
            for nv in normals.iter_mut() {
                *nv = nv.try_normalize().unwrap_or(face);
            }
        }
        let (objects, primitive_of) = (&mut self.objects, &mut self.primitive_of);
        let mut emitted = 0usize;
        let mut failed = None;
        let result = triangulate(vertices, &mut self.indices[..n], |[a, b, c]| {
            if failed.is_some() {
                return;
            }
            let corners = [vertices[a], vertices[b], vertices[c]];
            let shape = if patch {
                Shape::smooth_triangle(corners, [normals[a], normals[b], normals[c]])
            } else {
                Shape::triangle(corners[0], corners[1], corners[2])
            };
            match shape {
                Ok(shape) => {
                    let object = Object { shape, material };
                    match push(objects, primitive_of, keyword, object, prim) {
                        Ok(()) => emitted += 1,
                        Err(e) => failed = Some(e),
                    }
                }
                // A triangle of no area in `R` is invisible and left out, unless its area overflows.
                Err(_) => {
                    let n = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
                    if !n.length_squared().is_finite() {
                        failed = Some(too_large(keyword));
                    }
                }
            }
        });
        if let Some(e) = failed {
            return Err(e);
        }
        match result {
            Ok(()) => {}
            Err(PolygonError::NoArea) if newell_normal(vertices).is_finite() => {}
            Err(PolygonError::NoArea) => return Err(too_large(keyword)),
            // Ruled out above; kept so that a change in the core gives an error, not a panic.
            Err(PolygonError::TooFewVertices) => {
                return Err(Fail::new(count.span, ErrorKind::TooFewVertices))
            }
            Err(PolygonError::ScratchTooSmall) => {
                return Err(Fail::new(
                    count.span,
                    ErrorKind::TooMany {
                        what: "polygon vertices",
                        capacity,
                    },
                ))
            }
        }
        if emitted == 0 {
            self.skipped += 1;
        }
        Ok(())
    }

    /// Ends building: scales the lights and lends out the scene.
    fn finish(mut self, end: &'s str) -> Checked<'s, ParsedNff<'b, R>> {
        let Some((_, camera, width, height)) = self.camera else {
            return Err(Fail::new(
                end,
                ErrorKind::MissingEntity { what: "`v` (view)" },
            ));
        };
        // Each light's intensity is its colour times 1 / sqrt(number of lights).
        let lights = self.lights.as_mut_slice();
        let scale = R::from_f64(lights.len() as f64).sqrt().recip();
        for l in lights.iter_mut() {
            l.intensity = l.intensity * scale;
        }
        let mut scene = Scene::new(
            self.objects.into_slice(),
            self.materials.into_slice(),
            self.lights.into_slice(),
        );
        scene.camera = camera;
        scene.background = self.background.map_or(Rgb::BLACK, |(_, c)| c);
        scene.ambient = Rgb::splat(R::from_f64(NFF_AMBIENT));
        scene.outside_ior = R::ONE;
        scene.settings = RenderSettings::default();
        Ok(ParsedNff {
            scene,
            width,
            height,
            primitive_of: self.primitive_of.into_slice(),
            primitives: self.primitives,
            skipped: self.skipped,
        })
    }
}

/// The error of a polygon whose size overflows the numeric type.
fn too_large(keyword: &str) -> Fail<'_> {
    Fail::new(
        keyword,
        ErrorKind::Degenerate {
            why: "polygon too large for the numeric type",
        },
    )
}

/// Stores an object (within the working range of the numeric type) and the primitive it came from;
/// `primitive_of` is left alone when it has no storage.
fn push<'s, R: Real>(
    objects: &mut Pool<'_, Object<R>>,
    primitive_of: &mut Pool<'_, u32>,
    keyword: &'s str,
    object: Object<R>,
    primitive: u32,
) -> Checked<'s, ()> {
    let record = primitive_of.capacity() > 0;
    let capacity = if record {
        objects.capacity().min(primitive_of.capacity())
    } else {
        objects.capacity()
    };
    let too_many = Fail::new(
        keyword,
        ErrorKind::TooMany {
            what: "objects",
            capacity,
        },
    );
    if objects.len() >= capacity {
        return Err(too_many);
    }
    snell_core::check_limits(&object.shape).map_err(|e| Fail::new(keyword, ErrorKind::Limit(e)))?;
    objects.push(object).map_err(|_| too_many)?;
    if record {
        primitive_of.push(primitive).map_err(|_| too_many)?;
    }
    Ok(())
}

/// The material of an `f`: `Kd` a Lambert lobe of the colour, `Ks` a white mirror and (for `Shine` below
/// [`NFF_NO_HIGHLIGHT`]) a Phong highlight of that exponent, `T` a dielectric of index `ior` (ignored when
/// `T` is 0). Lobes of weight 0 are left out.
fn material<'s, R: Real>(n: &FillNode<'s>) -> Checked<'s, Material<R>> {
    let color = color::<R>(n.color, "colour")?;
    let kd = non_negative::<R>(n.kd, "Kd")?;
    let ks = non_negative::<R>(n.ks, "Ks")?;
    // `Shine` is converted only when it makes a highlight: SPD's "no highlight" `100000` is beyond the
    // range of fixed point.
    if n.shine.v < 0.0 {
        return Err(Fail::new(
            n.shine.span,
            ErrorKind::Negative { what: "Shine" },
        ));
    }
    let t = non_negative::<R>(n.t, "T")?;
    if t > R::ZERO && !cfg!(feature = "dielectrics") {
        return Err(Fail::new(
            n.t.span,
            ErrorKind::Disabled(BuildFeature::Dielectrics),
        ));
    }
    let mut components = [None; 4];
    if kd > R::ZERO {
        components[0] = Some(Component {
            weight: kd,
            lobe: Lobe::Lambert { color, ka: R::ONE },
        });
    }
    if ks > R::ZERO {
        components[1] = Some(Component {
            weight: ks,
            lobe: Lobe::Mirror { color: Rgb::WHITE },
        });
        if n.shine.v < NFF_NO_HIGHLIGHT {
            components[2] = Some(Component {
                weight: ks,
                lobe: Lobe::Highlight {
                    exponent: non_negative::<R>(n.shine, "Shine")?,
                },
            });
        }
    }
    if t > R::ZERO {
        components[3] = Some(Component {
            weight: t,
            lobe: Lobe::Dielectric(Dielectric {
                ior: ior::<R>(n.ior)?,
                absorption: Rgb::splat(R::ONE),
                priority: 0,
            }),
        });
    }
    let mut m = Material::default();
    for c in components.into_iter().flatten() {
        m.push(c).map_err(|e| {
            // Ruled out by the checks above; kept so that a change in the core gives an error.
            let kind = match e {
                MaterialError::BadIor => ErrorKind::IorBelowOne,
                MaterialError::TwoDielectrics => ErrorKind::TwoDielectrics,
                MaterialError::TooManyComponents => ErrorKind::TooManyComponents,
                MaterialError::BadValue => ErrorKind::Negative { what: "value" },
            };
            Fail::new(n.keyword, kind)
        })?;
    }
    Ok(m)
}

/// One edge `a -> b` of Newell's normal in `f64`, relative to `o` (as [`newell_normal`]).
fn newell_step(n: &mut [f64; 3], o: [f64; 3], a: [f64; 3], b: [f64; 3]) {
    let a = [a[0] - o[0], a[1] - o[1], a[2] - o[2]];
    let b = [b[0] - o[0], b[1] - o[1], b[2] - o[2]];
    n[0] += (a[1] - b[1]) * (a[2] + b[2]);
    n[1] += (a[2] - b[2]) * (a[0] + b[0]);
    n[2] += (a[0] - b[0]) * (a[1] + b[1]);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tokens(src: &str) -> Vec<&str> {
        let mut t = Tokens::new(src);
        let mut out = Vec::new();
        loop {
            match t.next() {
                "" => return out,
                w => out.push(w),
            }
        }
    }

    #[test]
    fn token_stream() {
        assert_eq!(
            tokens("\u{feff}v\nfrom 1 -0 1.11022e-16 # c\n#x\r\n\tat{1}"),
            ["v", "from", "1", "-0", "1.11022e-16", "at", "{", "1", "}"]
        );
        assert!(tokens(" # only\n").is_empty());
        let mut t = Tokens::new("s 1 2 3 4");
        assert_eq!(t.next(), "s");
        let start = t.mark();
        t.vec3().unwrap();
        assert_eq!(t.since(start), "1 2 3");
        assert_eq!(t.peek(), "4");
        assert_eq!(t.number().unwrap().v, 4.0);
        let end = t.next();
        assert_eq!((end, end.as_ptr()), ("", t.src[t.src.len()..].as_ptr()));
    }

    #[test]
    fn numbers_and_integers() {
        let mut t = Tokens::new("-0 1e400 x 12 1.5");
        assert_eq!(t.number().unwrap().v.to_bits(), (-0.0f64).to_bits());
        assert_eq!(t.number().unwrap_err().kind, ErrorKind::NotFinite);
        assert_eq!(
            t.number().unwrap_err(),
            Fail::new("x", ErrorKind::Expected("a number"))
        );
        assert_eq!(t.integer("n").unwrap().v, 12);
        assert_eq!(t.integer("n").unwrap_err().kind, ErrorKind::Expected("n"));
    }

    #[test]
    fn capacities_are_capped_by_the_text() {
        // The cap is exact: 6 bytes a vertex for `p`, 12 for `pp`.
        assert_eq!(
            nff_capacities("p 3 0 0 0 0 0 0 0 0 0").max_polygon_vertices,
            3
        );
        assert_eq!(
            nff_capacities("p 3 0 0 0 0 0 0 0 0 0 ").max_polygon_vertices,
            3
        );
        assert_eq!(
            nff_capacities("p 3 0 0 0 0 0 0 0 0 ").max_polygon_vertices,
            2
        );
        let caps = nff_capacities("p 4000000000 1 2 3 4 5 6");
        assert_eq!((caps.objects, caps.max_polygon_vertices), (0, 2));
        let caps = nff_capacities("pp 3 0 0 0 0 0 1 1 0 0 0 0 1 0 1 0 0 0 1");
        assert_eq!((caps.objects, caps.max_polygon_vertices), (1, 3));
        let caps = nff_capacities("p x s 1 2 3 4 # s\nl 1 2 3 f");
        assert_eq!((caps.objects, caps.lights, caps.materials), (1, 1, 1));
    }
}
