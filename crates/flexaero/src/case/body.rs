//! Closed bodies for the panel method (`[[body]]`): bodies of revolution or surface meshes
//! read from a file.
//!
//! In the case file a body is one flat table with a `kind` and the keys of that kind; in
//! Rust it is a [`Body`] whose [`BodyShape`] holds exactly the values its kind uses, so a
//! key of another kind is an error when the file is read, not a field checked by hand.

use std::path::PathBuf;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::check::{check, check_count, check_finite, closed, invalid, open_closed};
use crate::FlexaeroError;

/// A closed body for the panel method.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "BodyKeys", into = "BodyKeys")]
pub struct Body {
    /// Body name (unique among bodies and surfaces), e.g. "hull".
    pub name: String,
    /// The geometry.
    pub shape: BodyShape,
    /// Model only y ≥ 0 and mirror it about y = 0.
    pub symmetric: bool,
    /// Nose position of a body of revolution [m], global frame.
    pub origin_m: [f64; 3],
}

/// The geometry of a [`Body`].
#[derive(Debug, Clone, PartialEq)]
pub enum BodyShape {
    /// A body of revolution about the axis through `origin_m` along +x.
    Revolution {
        /// The meridian profile.
        profile: RevolutionProfile,
        /// Panels along the axis, [2, 2000].
        n_axial: usize,
        /// Panels around the full circumference, even, [4, 4000].
        n_circumferential: usize,
    },
    /// A surface mesh read from a file.
    MeshFile {
        /// The file, relative to the case file's folder.
        path: PathBuf,
        /// Its format.
        format: MeshFormat,
    },
}

/// Meridian profiles of bodies of revolution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RevolutionProfile {
    /// A sphere.
    Sphere {
        /// Radius [m], (0, 1e3].
        radius_m: f64,
    },
    /// A prolate ellipsoid.
    ProlateEllipsoid {
        /// Length [m], (0, 1e3].
        length_m: f64,
        /// Largest diameter [m], (0, length_m].
        diameter_m: f64,
    },
    /// The Landweber–Gertler series 58 parent hull.
    Gertler {
        /// Length [m], (0, 1e3].
        length_m: f64,
        /// Fineness ratio L/D [-], [2, 20].
        slenderness: f64,
    },
}

/// Kinds of [`Body`] (the `kind` key).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum BodyKind {
    /// Sphere of radius `radius_m`.
    Sphere,
    /// Prolate ellipsoid of `length_m` and `diameter_m`.
    ProlateEllipsoid,
    /// Gertler series 58 parent hull of `length_m` and fineness ratio `slenderness`.
    Gertler,
    /// A surface mesh read from `mesh_file`.
    MeshFile,
}

impl BodyKind {
    fn name(self) -> &'static str {
        match self {
            BodyKind::Sphere => "sphere",
            BodyKind::ProlateEllipsoid => "prolate-ellipsoid",
            BodyKind::Gertler => "gertler",
            BodyKind::MeshFile => "mesh-file",
        }
    }
}

/// Surface mesh file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum MeshFormat {
    /// Nastran bulk data: GRID, CQUAD4, CTRIA3 (free or small field).
    Nastran,
    /// `N`, N lines `x y z`, `M`, M lines of 3 or 4 zero-based node indices.
    NodeConnectivity,
}

/// A closed body for the panel method (`aero.kind = "panel"` only), as the case file writes
/// it: a body of revolution about the axis through `origin_m` along +x, or a surface mesh
/// read from `mesh_file`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct BodyKeys {
    /// Body name (unique among bodies and surfaces), e.g. "hull".
    name: String,
    /// "sphere" (needs `radius_m`), "prolate-ellipsoid" (`length_m`, `diameter_m`), "gertler"
    /// (Landweber–Gertler series 58 parent hull, `length_m`, `slenderness`) or "mesh-file"
    /// (`mesh_file`, `mesh_format`).
    kind: BodyKind,
    /// Sphere radius [m], (0, 1e3].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    radius_m: Option<f64>,
    /// Body length [m], (0, 1e3].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    length_m: Option<f64>,
    /// Maximum diameter of the prolate ellipsoid [m], (0, length_m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    diameter_m: Option<f64>,
    /// Fineness ratio L/D of the Gertler hull [-], [2, 20].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    slenderness: Option<f64>,
    /// Surface mesh file, relative to the case file's folder (kind "mesh-file").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mesh_file: Option<PathBuf>,
    /// Format of `mesh_file`: "nastran" (GRID/CQUAD4/CTRIA3 bulk data) or "node-connectivity".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mesh_format: Option<MeshFormat>,
    /// Panels along the axis of a body of revolution, [2, 2000] (default 40).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    n_axial: Option<usize>,
    /// Panels around the full circumference of a body of revolution, even, [4, 4000]
    /// (default 32).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    n_circumferential: Option<usize>,
    /// Model only y ≥ 0 and mirror it about y = 0 (origin y must then be 0; a mesh file must
    /// then hold the y ≥ 0 half).
    #[serde(default)]
    symmetric: bool,
    /// Nose position of a body of revolution [m], global frame.
    #[serde(default)]
    origin_m: [f64; 3],
}

/// Default panels along the axis of a body of revolution.
pub const DEFAULT_N_AXIAL: usize = 40;
/// Default panels around a body of revolution.
pub const DEFAULT_N_CIRCUMFERENTIAL: usize = 32;

impl JsonSchema for Body {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Body".into()
    }
    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        BodyKeys::json_schema(generator)
    }
}

impl TryFrom<BodyKeys> for Body {
    type Error = String;

    fn try_from(k: BodyKeys) -> Result<Self, String> {
        let kind = k.kind.name();
        let required = |key: &str, v: Option<f64>| {
            v.ok_or_else(|| format!("{key} is required for kind = \"{kind}\""))
        };
        let mut used: Vec<&str> = Vec::new();
        let shape = match k.kind {
            BodyKind::MeshFile => {
                used.extend(["mesh_file", "mesh_format"]);
                match (&k.mesh_file, k.mesh_format) {
                    (Some(path), Some(format)) => BodyShape::MeshFile {
                        path: path.clone(),
                        format,
                    },
                    _ => {
                        return Err("kind = \"mesh-file\" needs mesh_file and mesh_format \
                                    (\"nastran\" or \"node-connectivity\")"
                            .into());
                    }
                }
            }
            revolution => {
                used.extend(["n_axial", "n_circumferential"]);
                let profile = match revolution {
                    BodyKind::Sphere => {
                        used.push("radius_m");
                        RevolutionProfile::Sphere {
                            radius_m: required("radius_m", k.radius_m)?,
                        }
                    }
                    BodyKind::ProlateEllipsoid => {
                        used.extend(["length_m", "diameter_m"]);
                        RevolutionProfile::ProlateEllipsoid {
                            length_m: required("length_m", k.length_m)?,
                            diameter_m: required("diameter_m", k.diameter_m)?,
                        }
                    }
                    _ => {
                        used.extend(["length_m", "slenderness"]);
                        RevolutionProfile::Gertler {
                            length_m: required("length_m", k.length_m)?,
                            slenderness: required("slenderness", k.slenderness)?,
                        }
                    }
                };
                BodyShape::Revolution {
                    profile,
                    n_axial: k.n_axial.unwrap_or(DEFAULT_N_AXIAL),
                    n_circumferential: k.n_circumferential.unwrap_or(DEFAULT_N_CIRCUMFERENTIAL),
                }
            }
        };
        for (key, given) in [
            ("radius_m", k.radius_m.is_some()),
            ("length_m", k.length_m.is_some()),
            ("diameter_m", k.diameter_m.is_some()),
            ("slenderness", k.slenderness.is_some()),
            ("mesh_file", k.mesh_file.is_some()),
            ("mesh_format", k.mesh_format.is_some()),
            ("n_axial", k.n_axial.is_some()),
            ("n_circumferential", k.n_circumferential.is_some()),
        ] {
            if given && !used.contains(&key) {
                return Err(format!("{key} is not used by kind = \"{kind}\""));
            }
        }
        Ok(Body {
            name: k.name,
            shape,
            symmetric: k.symmetric,
            origin_m: k.origin_m,
        })
    }
}

impl From<Body> for BodyKeys {
    fn from(b: Body) -> Self {
        let mut k = BodyKeys {
            name: b.name,
            kind: BodyKind::Sphere,
            radius_m: None,
            length_m: None,
            diameter_m: None,
            slenderness: None,
            mesh_file: None,
            mesh_format: None,
            n_axial: None,
            n_circumferential: None,
            symmetric: b.symmetric,
            origin_m: b.origin_m,
        };
        match b.shape {
            BodyShape::MeshFile { path, format } => {
                k.kind = BodyKind::MeshFile;
                k.mesh_file = Some(path);
                k.mesh_format = Some(format);
            }
            BodyShape::Revolution {
                profile,
                n_axial,
                n_circumferential,
            } => {
                k.n_axial = Some(n_axial);
                k.n_circumferential = Some(n_circumferential);
                match profile {
                    RevolutionProfile::Sphere { radius_m } => {
                        k.kind = BodyKind::Sphere;
                        k.radius_m = Some(radius_m);
                    }
                    RevolutionProfile::ProlateEllipsoid {
                        length_m,
                        diameter_m,
                    } => {
                        k.kind = BodyKind::ProlateEllipsoid;
                        k.length_m = Some(length_m);
                        k.diameter_m = Some(diameter_m);
                    }
                    RevolutionProfile::Gertler {
                        length_m,
                        slenderness,
                    } => {
                        k.kind = BodyKind::Gertler;
                        k.length_m = Some(length_m);
                        k.slenderness = Some(slenderness);
                    }
                }
            }
        }
        k
    }
}

impl Body {
    /// Panels of a generated body (0 for an imported mesh, counted when it is read).
    pub fn panel_count_estimate(&self) -> usize {
        match &self.shape {
            BodyShape::Revolution {
                n_axial,
                n_circumferential,
                ..
            } => n_axial * n_circumferential,
            BodyShape::MeshFile { .. } => 0,
        }
    }

    /// Checks every value of the body (`at`: its key, e.g. `body[0]`).
    pub(super) fn validate(&self, at: &str) -> Result<(), FlexaeroError> {
        if self.name.trim().is_empty() {
            return Err(invalid(format!("{at}.name"), "must not be empty"));
        }
        let length = |key: &str, v: f64| {
            check(
                &format!("{at}.{key}"),
                v,
                open_closed(0.0, 1e3),
                "(0, 1e3] m",
            )
        };
        if let BodyShape::Revolution {
            profile,
            n_axial,
            n_circumferential,
        } = &self.shape
        {
            match *profile {
                RevolutionProfile::Sphere { radius_m } => length("radius_m", radius_m)?,
                RevolutionProfile::ProlateEllipsoid {
                    length_m,
                    diameter_m,
                } => {
                    length("length_m", length_m)?;
                    check(
                        &format!("{at}.diameter_m"),
                        diameter_m,
                        open_closed(0.0, length_m),
                        &format!("(0, length_m = {length_m}] m"),
                    )?;
                }
                RevolutionProfile::Gertler {
                    length_m,
                    slenderness,
                } => {
                    length("length_m", length_m)?;
                    check(
                        &format!("{at}.slenderness"),
                        slenderness,
                        closed(2.0, 20.0),
                        "[2, 20]",
                    )?;
                }
            }
            check_count(&format!("{at}.n_axial"), *n_axial, 2, 2000)?;
            if !n_circumferential.is_multiple_of(2) {
                return Err(FlexaeroError::OutOfRange {
                    key: format!("{at}.n_circumferential"),
                    value: *n_circumferential as f64,
                    range: "even, [4, 4000]".into(),
                });
            }
            check_count(
                &format!("{at}.n_circumferential"),
                *n_circumferential,
                4,
                4000,
            )?;
        }
        for (k, v) in self.origin_m.iter().enumerate() {
            check_finite(&format!("{at}.origin_m[{k}]"), *v)?;
        }
        if self.symmetric && self.origin_m[1] != 0.0 {
            return Err(FlexaeroError::OutOfRange {
                key: format!("{at}.origin_m[1]"),
                value: self.origin_m[1],
                range: "0 for a symmetric body (its axis lies in the symmetry plane)".into(),
            });
        }
        Ok(())
    }
}
