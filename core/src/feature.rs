//! What this build compiles in: the cargo features a scene can need, as constants.
//!
//! The scene model is the same in every build (materials keep their dielectric lobes and texture
//! bindings, scenes their textures), so that parsers, storage and firmware compile unchanged; what a
//! feature removes is the code that renders it. The renderer branches on these constants where that code
//! begins, so without the feature the branch folds away and the code is not linked, and
//! [`crate::Renderer::new`] refuses a scene that would need it ([`crate::SceneError::Disabled`]) rather
//! than render it wrong. Without `antialias` the sampler is the one-ray-per-pixel loop and a setting of
//! more samples is refused (`AntialiasError::Disabled`, from [`crate::Antialias::check`]). The BVH and the numeric types beyond `f32` are API, not scene content: without
//! their features (`bvh`, `fixed`, `f64`) their items are not compiled at all.

/// Solid textures, bindings and selections are rendered (feature `textures`).
pub(crate) const TEXTURES: bool = cfg!(feature = "textures");
/// Image textures are rendered (feature `image-textures`).
pub(crate) const IMAGE_TEXTURES: bool = cfg!(feature = "image-textures");
/// Dielectrics are rendered (feature `dielectrics`).
pub(crate) const DIELECTRICS: bool = cfg!(feature = "dielectrics");
/// Pixels are supersampled (feature `antialias`).
pub(crate) const ANTIALIAS: bool = cfg!(feature = "antialias");

/// A compile-time (cargo) feature of snell-core that a scene can need.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BuildFeature {
    /// `textures`: solid textures and noise, texture bindings and selections.
    Textures,
    /// `image-textures`: image textures.
    ImageTextures,
    /// `dielectrics`: refraction, Fresnel, nested media, absorption.
    Dielectrics,
    /// `antialias`: stratified and adaptive supersampling (more than one sample per pixel).
    Antialias,
}

impl BuildFeature {
    /// Every feature a scene can need.
    pub const ALL: [BuildFeature; 4] = [
        BuildFeature::Textures,
        BuildFeature::ImageTextures,
        BuildFeature::Dielectrics,
        BuildFeature::Antialias,
    ];

    /// The cargo feature's name (`"image-textures"`).
    pub const fn name(self) -> &'static str {
        match self {
            BuildFeature::Textures => "textures",
            BuildFeature::ImageTextures => "image-textures",
            BuildFeature::Dielectrics => "dielectrics",
            BuildFeature::Antialias => "antialias",
        }
    }

    /// What it renders, for messages (`"image textures"`).
    pub const fn what(self) -> &'static str {
        match self {
            BuildFeature::Textures => "textures",
            BuildFeature::ImageTextures => "image textures",
            BuildFeature::Dielectrics => "dielectrics",
            BuildFeature::Antialias => "antialiasing",
        }
    }

    /// True when this build of snell-core has it.
    ///
    /// # Examples
    /// ```
    /// use snell_core::BuildFeature;
    /// for f in BuildFeature::ALL {
    ///     println!("{f}: {}", if f.enabled() { "on" } else { "off" });
    /// }
    /// ```
    pub const fn enabled(self) -> bool {
        match self {
            BuildFeature::Textures => TEXTURES,
            BuildFeature::ImageTextures => IMAGE_TEXTURES,
            BuildFeature::Dielectrics => DIELECTRICS,
            BuildFeature::Antialias => ANTIALIAS,
        }
    }
}

impl core::fmt::Display for BuildFeature {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}
