//! Reading scene files and parsing them into storage lent from `Vec`s.

use std::fmt;
use std::path::{Path, PathBuf};

use snell_core::{Light, Material, Object, Real, TexelFormat, Texture, TriangleUv};
use snell_dsl::{ErrorKind, MaterialName, NamedImage, ParseError, SceneBuffers};

use crate::texels::Texels;

/// A failure the command reports as one message and a non-zero exit.
#[derive(Debug)]
pub struct CliError {
    /// The complete message (for scene errors: `FILE:LINE:COL: error: ...` with the source line and caret).
    pub message: String,
}

impl CliError {
    /// An error with this message.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for CliError {}

/// Reads a scene file as UTF-8 text.
///
/// # Errors
/// A [`CliError`] naming the file and the reason.
pub fn read_scene_file(path: &Path) -> Result<String, CliError> {
    let bytes = std::fs::read(path).map_err(|e| {
        CliError::new(format!(
            "{}: error: cannot read scene: {}",
            path.display(),
            e
        ))
    })?;
    String::from_utf8(bytes).map_err(|e| not_utf8(path, e.as_bytes(), e.utf8_error().valid_up_to()))
}

/// The report for a scene file whose bytes stop being UTF-8 at `at`: the place as `FILE:LINE:COL`
/// (the column in characters, as the parser counts it), the offending byte, and the line up to it with a
/// caret under the byte, shown as the parser's reports show a line.
fn not_utf8(path: &Path, bytes: &[u8], at: usize) -> CliError {
    // Everything before `at` is valid UTF-8 by definition of `valid_up_to`.
    let valid = std::str::from_utf8(&bytes[..at]).unwrap_or_default();
    let line_start = valid.rfind('\n').map_or(0, |i| i + 1);
    let place = ParseError {
        line: valid.matches('\n').count() + 1,
        column: valid[line_start..].chars().count() + 1,
        offset: at,
        kind: ErrorKind::Expected("UTF-8 text"),
        found: "",
    };
    let byte = bytes.get(at).copied().unwrap_or(0);
    relabelled(
        &path.display().to_string(),
        valid,
        &place,
        format_args!("scene is not UTF-8 text (byte 0x{byte:02X} at offset {at})"),
    )
}

/// The parser's report of `e` in `src` with its message replaced by `message`: the place, then the
/// source line and caret as [`snell_dsl::Report`] shows them.
fn relabelled(file: &str, src: &str, e: &ParseError<'_>, message: fmt::Arguments<'_>) -> CliError {
    let report = e.report(file, src).to_string();
    let rest = report.split_once('\n').map_or("", |(_, rest)| rest);
    CliError::new(format!(
        "{file}:{}:{}: error: {message}\n{rest}",
        e.line, e.column
    ))
}

/// The format of a scene file, from its extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneFormat {
    /// The Snell scene language (`.snl`, and anything not `.nff`).
    Snl,
    /// The Neutral File Format of the Standard Procedural Databases (`.nff`).
    Nff,
}

impl SceneFormat {
    /// The format a file name implies: `.nff` (any case) is NFF, everything else the scene language.
    pub fn of(file: &str) -> Self {
        let lower = file.to_ascii_lowercase();
        if lower.ends_with(".nff") {
            SceneFormat::Nff
        } else {
            SceneFormat::Snl
        }
    }
}

/// A scene loaded from either format.
#[derive(Clone, Copy, Debug)]
pub struct LoadedScene<'b, R> {
    /// The scene over heap storage lent to the core.
    pub scene: snell_core::Scene<'b, R>,
    /// Default image width (the file's `image` or `resolution`).
    pub width: u32,
    /// Default image height.
    pub height: u32,
    /// For each object, the index of the primitive of the file it came from (an NFF polygon becomes
    /// several triangles); empty when objects and primitives are the same.
    pub primitive_of: &'b [u32],
    /// The file's format.
    pub format: SceneFormat,
    /// NFF polygons without area (collinear or coincident vertices) that gave no object: invisible,
    /// so skipped (`docs/nff.md`, "Degenerate input"); 0 for the scene language, which refuses them.
    pub skipped: usize,
}

impl<R> LoadedScene<'_, R> {
    /// The file's primitive that object `object` came from.
    pub fn primitive(&self, object: usize) -> usize {
        self.primitive_of
            .get(object)
            .map_or(object, |&p| p as usize)
    }
}

/// Parses `src` (read from `file`; `.nff` files as NFF, others as the scene language) into heap storage
/// sized for it and runs `f` on the result.
///
/// # Errors
/// The parse error, formatted with the file name, line, column and a caret; or whatever `f` returns.
pub fn with_scene<R: Real, T>(
    file: &str,
    src: &str,
    f: impl FnOnce(&LoadedScene<'_, R>) -> Result<T, CliError>,
) -> Result<T, CliError> {
    match SceneFormat::of(file) {
        SceneFormat::Snl => {
            let caps = snell_dsl::capacities(src);
            let mut objects = vec![Object::<R>::default(); caps.objects];
            let mut materials = vec![Material::<R>::default(); caps.materials];
            let mut lights = vec![Light::<R>::default(); caps.lights];
            let mut names = vec![MaterialName::default(); caps.materials];
            let mut textures = vec![Texture::<R>::default(); caps.textures];
            let mut texture_names = vec![MaterialName::default(); caps.textures];
            let mut triangle_uvs = vec![TriangleUv::<R>::default(); caps.triangle_uvs];
            let (loaded, failures) = load_images(file, src);
            let images: Vec<NamedImage<'_>> = loaded
                .iter()
                .map(|(name, t)| NamedImage {
                    name,
                    image: t.image(),
                })
                .collect();
            let buffers = SceneBuffers::new(&mut objects, &mut materials, &mut lights, &mut names)
                .with_textures(
                    &mut textures,
                    &mut texture_names,
                    &mut triangle_uvs,
                    &images,
                );
            let parsed = snell_dsl::parse_scene::<R>(src, buffers).map_err(|e| {
                // A name the parser was not lent because its file failed to load: that failure, at
                // the place the scene names it.
                let failed = if e.kind == ErrorKind::UnknownImage {
                    failures
                        .iter()
                        .find(|f| f.name == e.found.trim_matches('"'))
                } else {
                    None
                };
                if let Some(f) = failed {
                    let why = format_args!("image {:?} ({}): {}", f.name, f.path.display(), f.why);
                    return relabelled(file, src, &e, why);
                }
                let mut message = e.report(file, src).to_string();
                for f in &failures {
                    message.push_str(&f.to_string());
                    message.push('\n');
                }
                CliError::new(message)
            })?;
            f(&LoadedScene {
                scene: parsed.scene,
                width: parsed.width,
                height: parsed.height,
                primitive_of: &[],
                format: SceneFormat::Snl,
                skipped: 0,
            })
        }
        SceneFormat::Nff => {
            let caps = snell_dsl::nff_capacities(src);
            let mut objects = vec![Object::<R>::default(); caps.objects];
            let mut materials = vec![Material::<R>::default(); caps.materials];
            let mut lights = vec![Light::<R>::default(); caps.lights];
            let mut prims = vec![0u32; caps.objects];
            let mut verts = vec![snell_core::Vec3::<R>::ZERO; caps.max_polygon_vertices];
            let mut normals = vec![snell_core::Vec3::<R>::ZERO; caps.max_polygon_vertices];
            let mut scratch = vec![0u32; caps.max_polygon_vertices];
            let buffers = snell_dsl::NffBuffers::new(
                &mut objects,
                &mut materials,
                &mut lights,
                &mut prims,
                &mut verts,
                &mut normals,
                &mut scratch,
            );
            let parsed = snell_dsl::parse_nff::<R>(src, buffers)
                .map_err(|e| CliError::new(e.report(file, src).to_string()))?;
            f(&LoadedScene {
                scene: parsed.scene,
                width: parsed.width,
                height: parsed.height,
                primitive_of: parsed.primitive_of,
                format: SceneFormat::Nff,
                skipped: parsed.skipped,
            })
        }
    }
}

/// Reads the image files a scene names ([`snell_dsl::image_files`]), relative to the directory of the
/// scene file `file`, as RGB888 texels under the names the scene writes. Files that cannot be read are
/// returned as failures beside the others: the parser then refuses the texture that names one, and
/// [`with_scene`] reports the failure at that place.
pub fn load_images(file: &str, src: &str) -> (Vec<(String, Texels)>, Vec<ImageFailure>) {
    let dir = Path::new(file).parent().unwrap_or(Path::new(""));
    let mut loaded: Vec<(String, Texels)> = Vec::new();
    let mut failures: Vec<ImageFailure> = Vec::new();
    for name in snell_dsl::image_files(src) {
        if loaded.iter().any(|(n, _)| n == name) || failures.iter().any(|f| f.name == name) {
            continue;
        }
        let path = dir.join(name);
        match crate::texels::load_or_why(&path, TexelFormat::Rgb888) {
            Ok(t) => loaded.push((name.to_string(), t)),
            Err(why) => failures.push(ImageFailure {
                name: name.to_string(),
                path,
                why,
            }),
        }
    }
    (loaded, failures)
}

/// An image a scene names that could not be loaded.
#[derive(Debug)]
pub struct ImageFailure {
    /// The name as the scene writes it.
    pub name: String,
    /// Where it was looked for (relative to the scene's directory).
    pub path: PathBuf,
    /// Why it could not be loaded (`cannot read image: ...`).
    pub why: String,
}

impl fmt::Display for ImageFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: error: {}", self.path.display(), self.why)
    }
}

/// Heap storage for a scene's BVH, lent to the core.
#[derive(Debug, Default)]
pub struct AccelStorage<R> {
    nodes: Vec<snell_core::BvhNode<R>>,
    indices: Vec<u32>,
}

impl<R: Real> AccelStorage<R> {
    /// Empty storage; [`AccelStorage::renderer`] sizes it for the scene.
    pub fn new() -> Self {
        Self {
            nodes: Vec::new(),
            indices: Vec::new(),
        }
    }

    /// A renderer for `scene`, with a BVH built into this storage when the scene is large enough for one
    /// to pay ([`snell_core::FLAT_LIST_MAX`]).
    ///
    /// # Errors
    /// The scene's validation error or the BVH build error, prefixed with `file`.
    pub fn renderer<'s, 'a>(
        &'s mut self,
        file: &str,
        scene: &'s snell_core::Scene<'a, R>,
    ) -> Result<snell_core::Renderer<'s, 'a, R>, CliError> {
        let err = |e: &dyn fmt::Display| CliError::new(format!("{file}: error: {e}"));
        if scene.objects.len() <= snell_core::FLAT_LIST_MAX {
            return snell_core::Renderer::new(scene).map_err(|e| err(&e));
        }
        let (n, i) = snell_core::bvh::storage_for(scene.objects.len());
        self.nodes = vec![snell_core::BvhNode::default(); n];
        self.indices = vec![0; i];
        let bvh = snell_core::Bvh::build(scene.objects, &mut self.nodes, &mut self.indices)
            .map_err(|e| err(&e))?;
        snell_core::Renderer::with_bvh(scene, bvh).map_err(|e| err(&e))
    }
}
