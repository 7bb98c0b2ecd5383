//! Materials: weighted combinations of a closed set of lobes, the way NFF's `Kd`, `Ks` and `T` combine.

use heapless::Vec as HVec;

use crate::real::Real;
use crate::texture::scalar;
use crate::vec3::Rgb;

/// At most this many components make up one material (one of each lobe kind, typically).
pub const MAX_COMPONENTS: usize = 4;

/// At most this many textures drive one material (one per component, say).
pub const MAX_BINDINGS: usize = 4;

/// What a texture drives in a material's component.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TextureTarget {
    /// The colour of a Lambert or mirror lobe is multiplied by the texture's value (give the lobe colour 1
    /// to take the texture's colour as is).
    Color,
    /// The component's weight (and a Lambert lobe's ambient coefficient `ka`, so that the whole lobe fades)
    /// is multiplied by the texture's [`crate::texture::scalar`] (the mean of its channels, clamped to
    /// `[0, 1]`).
    Weight,
    /// The component's weight is multiplied by one minus the texture's scalar: paired with
    /// [`TextureTarget::Weight`] on another component, the texture moves weight from one lobe to the
    /// other (diffuse where the mask is black, glass where it is white).
    InverseWeight,
}

/// A texture driving one component of a material.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TextureBinding {
    /// Index of the component in [`Material::components`].
    pub component: u8,
    /// What the texture drives.
    pub target: TextureTarget,
    /// Index into [`crate::Scene::textures`].
    pub texture: u16,
}

/// Why a texture cannot be bound to a material.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BindError {
    /// The material has no component of that index.
    NoComponent,
    /// A colour binding on a lobe without a colour (highlight, dielectric).
    NoColor,
    /// More than [`MAX_BINDINGS`] bindings.
    TooMany,
}

impl core::fmt::Display for BindError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            BindError::NoComponent => "the material has no such component",
            BindError::NoColor => "only lambert and mirror components have a colour to texture",
            BindError::TooMany => "too many textures on one material",
        })
    }
}

impl core::error::Error for BindError {}

/// A material that is one of two whole materials at each point, by a texture: `materials[0]` where the
/// texture's [`crate::texture::scalar`] is below 1/2, `materials[1]` elsewhere (a checker of glass and
/// mirror tiles). The two must be plain materials, not selections themselves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Select {
    /// Index into [`crate::Scene::textures`].
    pub texture: u16,
    /// Indices into [`crate::Scene::materials`].
    pub materials: [u16; 2],
}

/// A transparent medium bounded by the surfaces of the objects that use it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dielectric<R> {
    /// Index of refraction, at least 1.
    pub ior: R,
    /// Per-channel transmittance per unit distance (Beer-Lambert): a path of length `d` inside keeps
    /// `absorption^d`. `(1, 1, 1)` is clear.
    pub absorption: Rgb<R>,
    /// Nesting priority (Schmidt and Budge 2002): inside a medium of higher priority, the surfaces of media
    /// with lower priority are false interfaces and are passed through. Equal priorities (the default, 0)
    /// give plain nesting: for properly nested objects every surface is a real interface; where objects
    /// of equal priority overlap, the one entered last is the medium, and leaving the other inside it is a
    /// false interface.
    pub priority: u8,
}

/// One lobe of a material. The weight it is combined with lives in [`Component`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Lobe<R> {
    /// Diffuse reflection: `ambient * ka * colour + sum over unshadowed lights of CL * kd * cos * colour`,
    /// with `kd` the component's weight.
    Lambert {
        /// Surface colour.
        color: Rgb<R>,
        /// Ambient coefficient.
        ka: R,
    },
    /// Phong highlight `CL * ks * max(0, R . V)^exponent`, `R` the light direction mirrored about the normal,
    /// `V` towards the viewer, `ks` the component's weight. The highlight takes the light's colour.
    Highlight {
        /// Phong exponent.
        exponent: R,
    },
    /// Perfect mirror `R = V + 2 c1 N` with this reflectance colour (times the weight).
    Mirror {
        /// Reflectance.
        color: Rgb<R>,
    },
    /// A dielectric interface: Fresnel-weighted reflection and refraction into or out of the medium.
    Dielectric(Dielectric<R>),
}

/// A lobe and its weight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Component<R> {
    /// The weight (`Kd` for Lambert, `Ks` for highlights, `T` for dielectrics, a scale for mirrors).
    pub weight: R,
    /// The lobe.
    pub lobe: Lobe<R>,
}

/// Why a material is not valid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MaterialError {
    /// More than [`MAX_COMPONENTS`] components.
    TooManyComponents,
    /// More than one dielectric component: a surface bounds at most one medium.
    TwoDielectrics,
    /// A weight, colour or coefficient is negative or not finite.
    BadValue,
    /// An index of refraction below 1 or not finite.
    BadIor,
}

impl core::fmt::Display for MaterialError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            MaterialError::TooManyComponents => "too many components in one material",
            MaterialError::TwoDielectrics => "a material can have at most one dielectric component",
            MaterialError::BadValue => "weights and colours must be finite and not negative",
            MaterialError::BadIor => "index of refraction must be finite and at least 1",
        })
    }
}

impl core::error::Error for MaterialError {}

/// A material: up to [`MAX_COMPONENTS`] weighted lobes, with up to [`MAX_BINDINGS`] textures driving their
/// colours and weights; or a [`Select`]ion of two materials by a texture.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Material<R> {
    components: HVec<Component<R>, MAX_COMPONENTS>,
    dielectric: Option<u8>,
    bindings: HVec<TextureBinding, MAX_BINDINGS>,
    select: Option<Select>,
    /// The components summed per kind, kept with them.
    lobes: Lobes<R>,
}

/// What shading needs of a material's components, summed per kind of lobe in the components' order:
/// made whenever they change ([`Material::push`], [`Material::shade_into`]), so that the tracer shades
/// a hit without walking the components and matching their kinds (x86-64: the business card 5.4% fewer
/// instructions).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Lobes<R> {
    /// Sum of `colour * ka` over the Lambert lobes: the ambient term before the scene's ambient light.
    pub ambient: Rgb<R>,
    /// Sum of `kd * colour` over the Lambert lobes: the diffuse term before `cos` and the light.
    pub diffuse: Rgb<R>,
    /// Sum of `colour * weight` over the mirror lobes.
    pub mirror: Rgb<R>,
    /// `(ks, exponent)` of each highlight lobe, the first `highlight_count`.
    pub highlights: [(R, R); MAX_COMPONENTS],
    pub highlight_count: u8,
    /// A Lambert or highlight lobe of positive weight: the material needs lights.
    pub needs_lights: bool,
}

/// Equal sums: the highlights past the count (left from an earlier material) do not count.
impl<R: PartialEq> PartialEq for Lobes<R> {
    fn eq(&self, o: &Self) -> bool {
        self.ambient == o.ambient
            && self.diffuse == o.diffuse
            && self.mirror == o.mirror
            && self.highlights[..usize::from(self.highlight_count)]
                == o.highlights[..usize::from(o.highlight_count)]
            && self.needs_lights == o.needs_lights
    }
}

impl<R: Real> Lobes<R> {
    /// Makes these the sums of `components`. The sums are formed in locals and stored once: written
    /// field by field from zeros, LLVM merged the stores into a `memset` call, on ARM dearer than the
    /// sums (a textured hit does this for every hit).
    fn sum(&mut self, components: &[Component<R>]) {
        let (mut ambient, mut diffuse, mut mirror) = (Rgb::BLACK, Rgb::BLACK, Rgb::BLACK);
        let mut count = 0u8;
        let mut needs_lights = false;
        for c in components {
            match c.lobe {
                Lobe::Lambert { color, ka } => {
                    ambient += color * ka;
                    diffuse += color * c.weight;
                    needs_lights |= c.weight > R::ZERO;
                }
                Lobe::Highlight { exponent } => {
                    // Never full: as many entries as components.
                    if let Some(h) = self.highlights.get_mut(usize::from(count)) {
                        *h = (c.weight, exponent);
                        count += 1;
                    }
                    needs_lights |= c.weight > R::ZERO;
                }
                Lobe::Mirror { color } => mirror += color * c.weight,
                Lobe::Dielectric(_) => {}
            }
        }
        self.ambient = ambient;
        self.diffuse = diffuse;
        self.mirror = mirror;
        self.highlight_count = count;
        self.needs_lights = needs_lights;
    }
}

/// Applies a texture's value `v` to component `c` as `target` says.
#[inline(always)]
fn bind<R: Real>(c: &mut Component<R>, target: TextureTarget, v: Rgb<R>) {
    match target {
        TextureTarget::Color => match &mut c.lobe {
            Lobe::Lambert { color, .. } | Lobe::Mirror { color } => *color *= v,
            _ => {}
        },
        TextureTarget::Weight | TextureTarget::InverseWeight => {
            let s = scalar(v);
            let k = if target == TextureTarget::Weight {
                s
            } else {
                R::ONE - s
            };
            c.weight *= k;
            // The whole lobe fades: a Lambert lobe's ambient term too.
            if let Lobe::Lambert { ka, .. } = &mut c.lobe {
                *ka *= k;
            }
        }
    }
}

fn non_negative<R: Real>(v: R) -> bool {
    v.is_finite() && v >= R::ZERO
}

fn non_negative_rgb<R: Real>(c: Rgb<R>) -> bool {
    non_negative(c.r) && non_negative(c.g) && non_negative(c.b)
}

impl<R: Real> Material<R> {
    /// A material of the given components.
    ///
    /// # Errors
    /// [`MaterialError`] for too many components, two dielectrics, or out-of-range values.
    pub fn new(components: &[Component<R>]) -> Result<Self, MaterialError> {
        let mut m = Material::default();
        for c in components {
            m.push(*c)?;
        }
        Ok(m)
    }

    /// Adds a component.
    ///
    /// # Errors
    /// As for [`Material::new`].
    pub fn push(&mut self, c: Component<R>) -> Result<(), MaterialError> {
        if !non_negative(c.weight) {
            return Err(MaterialError::BadValue);
        }
        match c.lobe {
            Lobe::Lambert { color, ka } => {
                if !non_negative_rgb(color) || !non_negative(ka) {
                    return Err(MaterialError::BadValue);
                }
            }
            Lobe::Highlight { exponent } => {
                if !non_negative(exponent) {
                    return Err(MaterialError::BadValue);
                }
            }
            Lobe::Mirror { color } => {
                if !non_negative_rgb(color) {
                    return Err(MaterialError::BadValue);
                }
            }
            Lobe::Dielectric(d) => {
                if self.dielectric.is_some() {
                    return Err(MaterialError::TwoDielectrics);
                }
                if !(d.ior.is_finite() && d.ior >= R::ONE) {
                    return Err(MaterialError::BadIor);
                }
                if !non_negative_rgb(d.absorption) {
                    return Err(MaterialError::BadValue);
                }
            }
        }
        let index = self.components.len() as u8;
        self.components
            .push(c)
            .map_err(|_| MaterialError::TooManyComponents)?;
        if matches!(c.lobe, Lobe::Dielectric(_)) {
            self.dielectric = Some(index);
        }
        self.lobes.sum(&self.components);
        Ok(())
    }

    /// The components.
    #[inline(always)]
    pub fn components(&self) -> &[Component<R>] {
        &self.components
    }

    /// The dielectric component, if any, and its weight.
    #[inline(always)]
    pub fn dielectric(&self) -> Option<(R, &Dielectric<R>)> {
        let i = self.dielectric? as usize;
        match &self.components[i].lobe {
            Lobe::Dielectric(d) => Some((self.components[i].weight, d)),
            _ => None,
        }
    }

    /// A material that is `materials[0]` or `materials[1]` at each point, by `texture`; see [`Select`].
    /// Components added to it are not used.
    pub fn select(texture: u16, materials: [u16; 2]) -> Self {
        Self {
            select: Some(Select { texture, materials }),
            ..Self::default()
        }
    }

    /// The selection, for a material made by [`Material::select`].
    #[inline(always)]
    pub fn selection(&self) -> Option<Select> {
        self.select
    }

    /// Lets a texture drive a component's colour or weight.
    ///
    /// # Errors
    /// [`BindError`] for a missing component, a colour binding on a lobe without colour, or too many
    /// bindings.
    pub fn bind(&mut self, b: TextureBinding) -> Result<(), BindError> {
        let c = self
            .components
            .get(b.component as usize)
            .ok_or(BindError::NoComponent)?;
        if b.target == TextureTarget::Color
            && !matches!(c.lobe, Lobe::Lambert { .. } | Lobe::Mirror { .. })
        {
            return Err(BindError::NoColor);
        }
        self.bindings.push(b).map_err(|_| BindError::TooMany)
    }

    /// The texture bindings.
    #[inline(always)]
    pub fn bindings(&self) -> &[TextureBinding] {
        &self.bindings
    }

    /// The material at one point: a copy with every binding applied, `value(t)` being the value of texture
    /// `t` there. Colour bindings multiply the lobe's colour, weight bindings its weight (see
    /// [`TextureTarget`]).
    pub fn shade(&self, value: impl FnMut(u16) -> Rgb<R>) -> Self {
        let mut m = Material::default();
        self.shade_into(&mut m, value);
        m
    }

    /// [`Material::shade`], written into `m` (whatever it held is replaced): the tracer shades a hit's
    /// material in place instead of moving a copy through the stack.
    // Inlined into the tracer's one call (`Renderer::textured_surface`, itself out of line) and
    // `shade`: out of line, each textured hit paid a call and the closure's.
    #[inline(always)]
    pub fn shade_into(&self, m: &mut Self, mut value: impl FnMut(u16) -> Rgb<R>) {
        // A clone without the bindings (which the shaded material does not keep), field by field.
        m.components.clear();
        for c in &self.components {
            // Never full: both hold at most MAX_COMPONENTS.
            let _ = m.components.push(*c);
        }
        m.dielectric = self.dielectric;
        m.select = self.select;
        m.bindings.clear();
        for b in &self.bindings {
            let v = value(b.texture);
            if let Some(c) = m.components.get_mut(b.component as usize) {
                bind(c, b.target, v);
            }
        }
        m.lobes.sum(&m.components);
    }

    /// The weight of the dielectric component at one point (its weight bindings applied, `value(t)` being
    /// the value of texture `t` there), without copying the material as [`Material::shade`] does.
    pub fn dielectric_weight_at(&self, mut value: impl FnMut(u16) -> Rgb<R>) -> Option<R> {
        let i = self.dielectric?;
        let mut c = self.components[i as usize];
        // A dielectric has no colour to bind ([`Material::bind`] refuses it): only weights apply.
        for b in self.bindings.iter().filter(|b| b.component == i) {
            if b.target != TextureTarget::Color {
                bind(&mut c, b.target, value(b.texture));
            }
        }
        Some(c.weight)
    }

    /// True when the material has a lobe that needs light: Lambert or highlight.
    #[inline(always)]
    pub fn needs_lights(&self) -> bool {
        self.lobes.needs_lights
    }

    /// The components summed per kind.
    #[inline(always)]
    pub(crate) fn lobes(&self) -> &Lobes<R> {
        &self.lobes
    }
}

// Seeded by the core's generator, which is built with `f64` and `fixed`.
#[cfg(all(test, feature = "f64", feature = "fixed"))]
mod tests {
    use super::*;
    use crate::test_rng::Rng;

    /// A random valid material of one to four components, with up to four random bindings.
    fn material(rng: &mut Rng) -> Material<f32> {
        let mut m = Material::default();
        let n = 1 + (rng.next() * 4.0) as usize;
        let color = |rng: &mut Rng| {
            let c = rng.next() as f32;
            Rgb::new(
                c,
                rng.next() as f32,
                if rng.next() < 0.2 { 0.0 } else { 0.7 },
            )
        };
        for _ in 0..n {
            let weight = if rng.next() < 0.2 {
                0.0
            } else {
                rng.range(0.0, 2.0) as f32
            };
            let lobe = match (rng.next() * 4.0) as u32 {
                0 => Lobe::Lambert {
                    color: color(rng),
                    ka: rng.next() as f32,
                },
                1 => Lobe::Highlight {
                    exponent: rng.range(1.0, 200.0) as f32,
                },
                2 => Lobe::Mirror { color: color(rng) },
                _ if m.dielectric().is_none() => Lobe::Dielectric(Dielectric {
                    ior: 1.5,
                    absorption: Rgb::WHITE,
                    priority: 0,
                }),
                _ => Lobe::Highlight { exponent: 8.0 },
            };
            m.push(Component { weight, lobe }).unwrap();
        }
        for _ in 0..(rng.next() * 5.0) as usize {
            let target = match (rng.next() * 3.0) as u32 {
                0 => TextureTarget::Color,
                1 => TextureTarget::Weight,
                _ => TextureTarget::InverseWeight,
            };
            let component = (rng.next() * n as f64) as u8;
            // Colour bindings on lobes without colour are refused: that is `bind`'s to test.
            let _ = m.bind(TextureBinding {
                component,
                target,
                texture: (rng.next() * 3.0) as u16,
            });
        }
        m
    }

    /// The sums the tracer shades with, walked from the components as the tracer once did per hit.
    fn walked(c: &[Component<f32>]) -> Lobes<f32> {
        let mut l = Lobes::default();
        for c in c {
            match c.lobe {
                Lobe::Lambert { color, ka } => {
                    l.ambient += color * ka;
                    l.diffuse += color * c.weight;
                }
                Lobe::Highlight { exponent } => {
                    l.highlights[usize::from(l.highlight_count)] = (c.weight, exponent);
                    l.highlight_count += 1;
                }
                Lobe::Mirror { color } => l.mirror += color * c.weight,
                Lobe::Dielectric(_) => {}
            }
        }
        l.needs_lights = c.iter().any(|c| {
            c.weight > 0.0 && matches!(c.lobe, Lobe::Lambert { .. } | Lobe::Highlight { .. })
        });
        l
    }

    fn check(m: &Material<f32>, what: &str, seed: u64) {
        let want = walked(m.components());
        assert_eq!(*m.lobes(), want, "{what}, seed {seed}: {m:?}");
        assert_eq!(m.needs_lights(), want.needs_lights, "{what}, seed {seed}");
    }

    /// The summed lobes follow the components wherever they change: as a material is built, and when
    /// textures shade it into a buffer that held another material (whose sums must not survive).
    #[test]
    fn lobes_are_the_sums_of_the_components_after_every_change() {
        for seed in 0..2000u64 {
            let mut rng = Rng(seed);
            let m = material(&mut rng);
            check(&m, "built", seed);
            let values = [
                Rgb::new(0.25f32, 0.5, 1.0),
                Rgb::splat(0.0),
                Rgb::new(2.0, 0.1, 0.3),
            ];
            let mut shaded = material(&mut rng);
            m.shade_into(&mut shaded, |t| values[usize::from(t)]);
            check(&shaded, "shaded", seed);
            assert_eq!(
                shaded.components().len(),
                m.components().len(),
                "seed {seed}"
            );
            assert_eq!(shaded, m.shade(|t| values[usize::from(t)]), "seed {seed}");
        }
    }
}
