//! Strip-theory viscous (skin-friction and form) drag, as in OpenAeroStruct's viscous drag
//! component and Raymer, *Aircraft Design: A Conceptual Approach*, 6th ed., 2018, §12.5.
//!
//! Per strip of chord c: Re_c = ρ V c / μ, transition at x_tr = k c (k = x_tr/c),
//!
//! - laminar (Blasius mean skin friction, Raymer eq. 12.25): C_f,lam(Re) = 1.328/√Re,
//! - turbulent (Raymer eq. 12.27): C_f,turb(Re) = 0.455 / ((log10 Re)^2.58 (1 + 0.144 M²)^0.65),
//! - mixed: the laminar run is replaced by turbulent flow over the whole chord minus a
//!   turbulent run of the laminar length (OpenAeroStruct):
//!   C_f = k C_f,lam(k Re_c) + C_f,turb(Re_c) − k C_f,turb(k Re_c),
//!
//! times Raymer's form factor (eq. 12.30)
//! FF = (1 + 0.6/(x/c)_m (t/c) + 100 (t/c)⁴) (1.34 M^0.18 cos^0.28 Λ_m),
//! times the wetted area S_wet ≈ 2 (1 + 0.2 t/c) S_strip; C_D,v = Σ C_f FF S_wet / S_ref.
//!
//! The compressibility factor 1.34 M^0.18 is a fit for M ≳ 0.2 (it is 1 at M ≈ 0.196 and
//! falls to 0 at M = 0); OpenAeroStruct applies it at every Mach number. At the Mach numbers
//! of sailplanes and race cars at 20–30 m/s (0.06–0.09) it lowers the form factor by
//! 13–20 % (29 % at M = 0.03), so it is an
//! explicit choice, [`FormFactorMach`]: [`FormFactorMach::Raymer`] (OpenAeroStruct's) or
//! [`FormFactorMach::None`] (the incompressible form factor, factor 1).

use crate::AeroError;

/// One spanwise strip for the viscous drag estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViscousStrip {
    /// Strip chord c \[m\], > 0.
    pub chord: f64,
    /// Full-vehicle planform area of the strip \[m²\] (both halves for a symmetric model), ≥ 0.
    pub area: f64,
    /// Thickness-to-chord ratio t/c \[-\], 0 ≤ t/c < 0.5.
    pub thickness_to_chord: f64,
    /// Chordwise position of maximum thickness (x/c)_m \[-\], 0 < (x/c)_m < 1.
    pub max_thickness_position: f64,
    /// Sweep of the maximum-thickness line Λ_m \[rad\], |Λ_m| < π/2.
    pub sweep: f64,
}

/// Skin-friction and form-factor model parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SkinFriction {
    /// Transition position x_tr/c \[-\], 0 (fully turbulent) ≤ x_tr/c ≤ 1 (fully laminar).
    pub transition_x_over_c: f64,
    /// The compressibility factor of the form factor.
    pub form_factor_mach: FormFactorMach,
}

/// The compressibility factor of Raymer's form factor (module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FormFactorMach {
    /// 1.34 M^0.18 (Raymer eq. 12.30, as OpenAeroStruct applies it at every Mach number).
    Raymer,
    /// 1: the incompressible form factor.
    None,
}

impl FormFactorMach {
    /// The factor at Mach number `mach`.
    pub fn factor(self, mach: f64) -> f64 {
        match self {
            FormFactorMach::Raymer => 1.34 * mach.powf(0.18),
            FormFactorMach::None => 1.0,
        }
    }

    /// d(ln factor)/dM at `mach`: 0.18/M for Raymer's, 0 for none.
    pub fn log_derivative(self, mach: f64) -> f64 {
        match self {
            FormFactorMach::Raymer => 0.18 / mach,
            FormFactorMach::None => 0.0,
        }
    }

    /// The Mach numbers the factor accepts, in words.
    fn mach_range(self) -> &'static str {
        match self {
            FormFactorMach::Raymer => "0 < M < 1 (Raymer's factor 1.34 M^0.18 vanishes at M = 0)",
            FormFactorMach::None => "0 <= M < 1",
        }
    }

    fn accepts(self, mach: f64) -> bool {
        match self {
            FormFactorMach::Raymer => mach > 0.0 && mach < 1.0,
            FormFactorMach::None => (0.0..1.0).contains(&mach),
        }
    }
}

/// Blasius laminar mean skin friction C_f = 1.328/√Re (Raymer eq. 12.25).
pub fn laminar_skin_friction(reynolds: f64) -> f64 {
    1.328 / reynolds.sqrt()
}

/// Turbulent mean skin friction C_f = 0.455/((log10 Re)^2.58 (1 + 0.144 M²)^0.65)
/// (Raymer eq. 12.27).
pub fn turbulent_skin_friction(reynolds: f64, mach: f64) -> f64 {
    0.455 / (reynolds.log10().powf(2.58) * (1.0 + 0.144 * mach * mach).powf(0.65))
}

/// Mixed laminar/turbulent mean skin friction of a flat plate of Reynolds number `re_c` with
/// transition at `k` = x_tr/c (OpenAeroStruct's equivalent-turbulent-length model, see the
/// module documentation).
pub fn mixed_skin_friction(re_c: f64, k: f64, mach: f64) -> f64 {
    let turbulent = turbulent_skin_friction(re_c, mach);
    if k <= 0.0 {
        return turbulent;
    }
    if k >= 1.0 {
        return laminar_skin_friction(re_c);
    }
    let re_tr = k * re_c;
    k * laminar_skin_friction(re_tr) + turbulent - k * turbulent_skin_friction(re_tr, mach)
}

/// Raymer's wing form factor (eq. 12.30):
/// FF = (1 + 0.6/(x/c)_m (t/c) + 100 (t/c)⁴) (1.34 M^0.18 cos^0.28 Λ_m).
pub fn form_factor(
    thickness_to_chord: f64,
    max_thickness_position: f64,
    sweep: f64,
    mach: f64,
) -> f64 {
    form_factor_with(
        thickness_to_chord,
        max_thickness_position,
        sweep,
        mach,
        FormFactorMach::Raymer,
    )
}

/// The form factor with the compressibility factor `compressibility`:
/// FF = (1 + 0.6/(x/c)_m (t/c) + 100 (t/c)⁴) · factor(M) · cos^0.28 Λ_m.
pub fn form_factor_with(
    thickness_to_chord: f64,
    max_thickness_position: f64,
    sweep: f64,
    mach: f64,
    compressibility: FormFactorMach,
) -> f64 {
    let tc = thickness_to_chord;
    (1.0 + 0.6 / max_thickness_position * tc + 100.0 * tc.powi(4))
        * (compressibility.factor(mach) * sweep.cos().powf(0.28))
}

fn out_of_range(quantity: &str, value: f64, range: &'static str) -> AeroError {
    AeroError::OutOfRange {
        quantity: quantity.to_string(),
        value,
        range,
    }
}

/// Viscous drag coefficient C_D,v = Σ_strips C_f(Re_c) FF S_wet / S_ref (see the module
/// documentation for each factor). `speed` \[m/s\], `density` \[kg/m³\], `viscosity` μ \[Pa s\],
/// `mach` \[-\], `reference_area` \[m²\]. With Raymer's compressibility factor 1.34 M^0.18 of the
/// form factor (it vanishes at M = 0) 0 < M < 1 is required, without it 0 ≤ M < 1.
#[allow(clippy::too_many_arguments)]
pub fn viscous_drag_coefficient(
    strips: &[ViscousStrip],
    speed: f64,
    density: f64,
    viscosity: f64,
    mach: f64,
    transition: &SkinFriction,
    reference_area: f64,
) -> Result<f64, AeroError> {
    if !(speed.is_finite() && speed > 0.0) {
        return Err(out_of_range("speed", speed, "> 0 m/s"));
    }
    if !(density.is_finite() && density > 0.0) {
        return Err(out_of_range("density", density, "> 0 kg/m^3"));
    }
    if !(viscosity.is_finite() && viscosity > 0.0) {
        return Err(out_of_range("viscosity", viscosity, "> 0 Pa s"));
    }
    let compressibility = transition.form_factor_mach;
    if !compressibility.accepts(mach) {
        return Err(out_of_range("mach", mach, compressibility.mach_range()));
    }
    let k = transition.transition_x_over_c;
    if !(0.0..=1.0).contains(&k) {
        return Err(out_of_range("transition_x_over_c", k, "0 <= x_tr/c <= 1"));
    }
    if !(reference_area.is_finite() && reference_area > 0.0) {
        return Err(out_of_range("reference_area", reference_area, "> 0 m^2"));
    }
    let mut d_over_q = 0.0;
    for s in strips {
        if !(s.chord.is_finite() && s.chord > 0.0) {
            return Err(out_of_range("strip chord", s.chord, "> 0 m"));
        }
        if !(s.area.is_finite() && s.area >= 0.0) {
            return Err(out_of_range("strip area", s.area, ">= 0 m^2"));
        }
        if !(0.0..0.5).contains(&s.thickness_to_chord) {
            return Err(out_of_range(
                "thickness_to_chord",
                s.thickness_to_chord,
                "0 <= t/c < 0.5",
            ));
        }
        if !(s.max_thickness_position > 0.0 && s.max_thickness_position < 1.0) {
            return Err(out_of_range(
                "max_thickness_position",
                s.max_thickness_position,
                "0 < (x/c)_m < 1",
            ));
        }
        if !(s.sweep.abs() < std::f64::consts::FRAC_PI_2) {
            return Err(out_of_range("sweep", s.sweep, "|sweep| < pi/2 rad"));
        }
        let re_c = density * speed * s.chord / viscosity;
        let cf = mixed_skin_friction(re_c, k, mach);
        let ff = form_factor_with(
            s.thickness_to_chord,
            s.max_thickness_position,
            s.sweep,
            mach,
            compressibility,
        );
        let wetted = 2.0 * (1.0 + 0.2 * s.thickness_to_chord) * s.area;
        d_over_q += cf * ff * wetted;
    }
    Ok(d_over_q / reference_area)
}

/// d C_f,lam/d Re = −½ C_f,lam/Re (of [`laminar_skin_friction`]).
fn laminar_skin_friction_re(reynolds: f64) -> f64 {
    -0.5 * laminar_skin_friction(reynolds) / reynolds
}

/// (∂/∂Re, ∂/∂M) of [`turbulent_skin_friction`]: −C_f 2.58/(log10(Re) Re ln 10) and
/// −C_f 0.65 · 0.288 M/(1 + 0.144 M²).
fn turbulent_skin_friction_partials(reynolds: f64, mach: f64) -> (f64, f64) {
    let cf = turbulent_skin_friction(reynolds, mach);
    (
        -cf * 2.58 / (reynolds.log10() * reynolds * std::f64::consts::LN_10),
        -cf * 0.65 * 0.288 * mach / (1.0 + 0.144 * mach * mach),
    )
}

/// (∂/∂Re_c, ∂/∂M) of [`mixed_skin_friction`] (chain rule through Re_tr = k Re_c).
fn mixed_skin_friction_partials(re_c: f64, k: f64, mach: f64) -> (f64, f64) {
    let (t_re, t_m) = turbulent_skin_friction_partials(re_c, mach);
    if k <= 0.0 {
        return (t_re, t_m);
    }
    if k >= 1.0 {
        return (laminar_skin_friction_re(re_c), 0.0);
    }
    let re_tr = k * re_c;
    let (tt_re, tt_m) = turbulent_skin_friction_partials(re_tr, mach);
    (
        k * k * laminar_skin_friction_re(re_tr) + t_re - k * k * tt_re,
        t_m - k * tt_m,
    )
}

/// Airfoil data of one mesh strip for [`MeshViscousDrag`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StripSection {
    /// Thickness-to-chord ratio t/c \[-\], 0 ≤ t/c < 0.5.
    pub thickness_to_chord: f64,
    /// Chordwise position of maximum thickness (x/c)_m \[-\], 0 < (x/c)_m < 1.
    pub max_thickness_position: f64,
}

/// Flow of the viscous estimate: the Reynolds number Re_c = ρ U c/μ and the Mach number
/// M = U/a both follow the speed U.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViscousFlow {
    /// Speed U \[m/s\], > 0.
    pub speed: f64,
    /// Density ρ \[kg/m³\], > 0.
    pub density: f64,
    /// Dynamic viscosity μ \[Pa s\], > 0.
    pub viscosity: f64,
    /// Speed of sound a \[m/s\], > 0; 0 < U/a < 1.
    pub speed_of_sound: f64,
}

impl ViscousFlow {
    /// M = U/a.
    pub fn mach(&self) -> f64 {
        self.speed / self.speed_of_sound
    }
}

/// C_D,v of one surface and its gradient.
#[derive(Debug, Clone, PartialEq)]
pub struct ViscousDragGradient {
    /// C_D,v \[-\].
    pub value: f64,
    /// ∂C_D,v/∂X_v \[per m\], vertex order of the mesh.
    pub vertices: Vec<flexaero_core::Vec3>,
    /// ∂C_D,v/∂U \[per (m/s)\] (through Re_c and M = U/a).
    pub speed: f64,
}

/// Strip viscous drag of one surface computed from its (deformed) mesh vertices X, so that
/// the analysis and its gradient are one function.
///
/// For strip j between node columns j and j + 1 (nc = n_chord_nodes − 1):
/// - column chord vector e_q = X(nc, q) − X(0, q), column chord c_q = |e_q|;
///   strip chord c = ½ (c_j + c_(j+1)) (as [`crate::vlm::StripLoad::chord`]);
/// - quarter-chord points Q_q = X(0, q) + ¼ e_q; strip width w = |(Q_(j+1) − Q_j)_yz| (the
///   y–z projection, as [`crate::vlm::StripLoad::width`]); full-vehicle area S_j = m c w,
///   m = 2 for a symmetric mesh;
/// - maximum-thickness points M_q = X(0, q) + ξ_j e_q with ξ_j = (x/c)_m of the strip (both
///   ends); d = M_(j+1) − M_j; sweep cos Λ_m = |d_yz|/|d|, Λ_m = atan2(|d_x|, |d_yz|);
/// - t/c and (x/c)_m of the strip from [`StripSection`];
///
/// and C_D,v = [`viscous_drag_coefficient`] of these strips with Re_c = ρ U c/μ, M = U/a
/// (Raymer, *Aircraft Design*, 6th ed., 2018, §12.5; OpenAeroStruct's viscous drag).
///
/// Difference from `flexaero::study::viscous_strips` (as of this writing): that function
/// takes the chord and width of the solver's strip loads (the same definitions on the same
/// mesh) but the sweep of the maximum-thickness line from the *undeformed* spanwise sections
/// (`SpanSection::chord_point`), and the Mach number of the flight condition held fixed; here
/// the sweep follows the deformed mesh and M follows U. On the undeformed mesh (whose
/// leading- and trailing-edge vertices are the sections' chord-line end points) and at
/// M = U/a the two give the same C_D,v.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshViscousDrag {
    /// Chordwise nodes of the mesh.
    pub n_chord_nodes: usize,
    /// Spanwise nodes of the mesh.
    pub n_span_nodes: usize,
    /// Half-span model mirrored about y = 0 (strip areas count twice).
    pub symmetric: bool,
    /// One section per strip (n_span_nodes − 1).
    pub sections: Vec<StripSection>,
    /// Transition model.
    pub transition: SkinFriction,
    /// Reference area S_ref \[m²\] of C_D,v (full vehicle), > 0.
    pub reference_area: f64,
}

impl MeshViscousDrag {
    /// The estimate for `mesh`'s topology. Errors: bad mesh size, a section count other than
    /// the strip count, sections or transition out of range, S_ref ≤ 0.
    pub fn new(
        mesh: &flexaero_geom::SurfaceMesh,
        sections: Vec<StripSection>,
        transition: SkinFriction,
        reference_area: f64,
    ) -> Result<Self, AeroError> {
        if mesh.n_chord_nodes < 2
            || mesh.n_span_nodes < 2
            || mesh.vertices.len() != mesh.n_chord_nodes * mesh.n_span_nodes
        {
            return Err(AeroError::InvalidMesh {
                surface: mesh.name.clone(),
                n_vertices: mesh.vertices.len(),
                n_chord_nodes: mesh.n_chord_nodes,
                n_span_nodes: mesh.n_span_nodes,
            });
        }
        if sections.len() != mesh.n_span_nodes - 1 {
            return Err(out_of_range(
                "number of strip sections",
                sections.len() as f64,
                "n_span_nodes - 1 (one per strip)",
            ));
        }
        for s in &sections {
            if !(0.0..0.5).contains(&s.thickness_to_chord) {
                return Err(out_of_range(
                    "thickness_to_chord",
                    s.thickness_to_chord,
                    "0 <= t/c < 0.5",
                ));
            }
            if !(s.max_thickness_position > 0.0 && s.max_thickness_position < 1.0) {
                return Err(out_of_range(
                    "max_thickness_position",
                    s.max_thickness_position,
                    "0 < (x/c)_m < 1",
                ));
            }
        }
        let k = transition.transition_x_over_c;
        if !(0.0..=1.0).contains(&k) {
            return Err(out_of_range("transition_x_over_c", k, "0 <= x_tr/c <= 1"));
        }
        if !(reference_area.is_finite() && reference_area > 0.0) {
            return Err(out_of_range("reference_area", reference_area, "> 0 m^2"));
        }
        Ok(Self {
            n_chord_nodes: mesh.n_chord_nodes,
            n_span_nodes: mesh.n_span_nodes,
            symmetric: mesh.symmetric,
            sections,
            transition,
            reference_area,
        })
    }

    fn check_vertices(&self, x: &[flexaero_core::Vec3]) -> Result<(), AeroError> {
        if x.len() != self.n_chord_nodes * self.n_span_nodes {
            return Err(out_of_range(
                "number of vertices",
                x.len() as f64,
                "n_chord_nodes * n_span_nodes",
            ));
        }
        if let Some(&c) = x.iter().flat_map(|v| v.iter()).find(|c| !c.is_finite()) {
            return Err(out_of_range("vertex coordinate [m]", c, "finite"));
        }
        Ok(())
    }

    /// Leading edge and chord vector of node column q.
    fn column(
        &self,
        x: &[flexaero_core::Vec3],
        q: usize,
    ) -> (flexaero_core::Vec3, flexaero_core::Vec3) {
        let nc = self.n_chord_nodes - 1;
        let le = x[q];
        (le, x[nc * self.n_span_nodes + q] - le)
    }

    /// The strips of the mesh X (definitions in the type documentation). Errors: wrong
    /// vertex count, non-finite vertices, a zero chord or a strip whose maximum-thickness
    /// line has no y–z extent (Λ_m = 90°).
    pub fn strips(&self, x: &[flexaero_core::Vec3]) -> Result<Vec<ViscousStrip>, AeroError> {
        self.check_vertices(x)?;
        let halves = if self.symmetric { 2.0 } else { 1.0 };
        let mut out = Vec::with_capacity(self.sections.len());
        for (j, s) in self.sections.iter().enumerate() {
            let (le0, e0) = self.column(x, j);
            let (le1, e1) = self.column(x, j + 1);
            let chord = 0.5 * (e0.norm() + e1.norm());
            let dq = (le1 + 0.25 * e1) - (le0 + 0.25 * e0);
            let width = dq.y.hypot(dq.z);
            let xi = s.max_thickness_position;
            let d = (le1 + xi * e1) - (le0 + xi * e0);
            let dyz = d.y.hypot(d.z);
            if !(dyz > 0.0) {
                return Err(out_of_range(
                    "strip max-thickness line y-z extent [m]",
                    dyz,
                    "> 0 (sweep < 90 deg)",
                ));
            }
            out.push(ViscousStrip {
                chord,
                area: halves * chord * width,
                thickness_to_chord: s.thickness_to_chord,
                max_thickness_position: xi,
                sweep: d.x.abs().atan2(dyz),
            });
        }
        Ok(out)
    }

    /// C_D,v of the mesh X in `flow` ([`viscous_drag_coefficient`] of [`Self::strips`]).
    pub fn drag_coefficient(
        &self,
        x: &[flexaero_core::Vec3],
        flow: &ViscousFlow,
    ) -> Result<f64, AeroError> {
        let strips = self.strips(x)?;
        self.coefficient_of(&strips, flow)
    }

    fn coefficient_of(
        &self,
        strips: &[ViscousStrip],
        flow: &ViscousFlow,
    ) -> Result<f64, AeroError> {
        if !(flow.speed_of_sound.is_finite() && flow.speed_of_sound > 0.0) {
            return Err(out_of_range(
                "speed of sound",
                flow.speed_of_sound,
                "> 0 m/s",
            ));
        }
        viscous_drag_coefficient(
            strips,
            flow.speed,
            flow.density,
            flow.viscosity,
            flow.mach(),
            &self.transition,
            self.reference_area,
        )
    }

    /// C_D,v and its exact gradient with respect to X and U: per strip
    /// T = C_f(Re_c, M) FF(M, cos Λ_m) S_wet, S_wet = 2 (1 + 0.2 t/c) m c w, with
    /// ∂T/∂c = C_f,Re (ρU/μ) FF S_wet + C_f FF S_wet/c, ∂T/∂w = C_f FF S_wet/w,
    /// ∂T/∂cos Λ_m = 0.28 T/cos Λ_m, ∂T/∂U = [C_f,Re (ρ c/μ) FF + (C_f,M FF + C_f FF ∂ln F/∂M)/a] S_wet
    /// (∂ln F/∂M = 0.18/M with Raymer's factor, 0 without),
    /// then c, w, cos Λ_m through the column chords, quarter-chord and maximum-thickness
    /// points to X.
    pub fn drag_coefficient_gradient(
        &self,
        x: &[flexaero_core::Vec3],
        flow: &ViscousFlow,
    ) -> Result<ViscousDragGradient, AeroError> {
        use flexaero_core::Vec3;
        let strips = self.strips(x)?;
        let value = self.coefficient_of(&strips, flow)?;
        let nn = self.n_span_nodes;
        let nc = self.n_chord_nodes - 1;
        let k = self.transition.transition_x_over_c;
        let mach = flow.mach();
        let halves = if self.symmetric { 2.0 } else { 1.0 };
        let mut vertices = vec![Vec3::zeros(); x.len()];
        let mut speed = 0.0;
        let inv_s = 1.0 / self.reference_area;
        for (j, s) in strips.iter().enumerate() {
            let (le0, e0) = self.column(x, j);
            let (le1, e1) = self.column(x, j + 1);
            let c = s.chord;
            let re = flow.density * flow.speed * c / flow.viscosity;
            let cf = mixed_skin_friction(re, k, mach);
            let (cf_re, cf_m) = mixed_skin_friction_partials(re, k, mach);
            let compressibility = self.transition.form_factor_mach;
            let ff = form_factor_with(
                s.thickness_to_chord,
                s.max_thickness_position,
                s.sweep,
                mach,
                compressibility,
            );
            let wet_per_cw = 2.0 * (1.0 + 0.2 * s.thickness_to_chord) * halves;
            let dq = (le1 + 0.25 * e1) - (le0 + 0.25 * e0);
            let w = dq.y.hypot(dq.z);
            let wet = wet_per_cw * c * w;
            let t = cf * ff * wet;
            let b_c = inv_s
                * (cf_re * flow.density * flow.speed / flow.viscosity * ff * wet
                    + cf * ff * wet_per_cw * w);
            let b_w = inv_s * cf * ff * wet_per_cw * c;
            speed += inv_s
                * (cf_re * flow.density * c / flow.viscosity * ff
                    + (cf_m * ff + cf * ff * compressibility.log_derivative(mach))
                        / flow.speed_of_sound)
                * wet;
            // c = ½(|e0| + |e1|), e = TE − LE.
            let g0 = e0 / e0.norm() * (0.5 * b_c);
            let g1 = e1 / e1.norm() * (0.5 * b_c);
            // w = |dq_yz|, dq = (¾ LE1 + ¼ TE1) − (¾ LE0 + ¼ TE0).
            let gdq = Vec3::new(0.0, dq.y, dq.z) * (b_w / w);
            // cos Λ = |d_yz|/|d|, d = ((1−ξ) LE1 + ξ TE1) − ((1−ξ) LE0 + ξ TE0).
            let xi = s.max_thickness_position;
            let d = (le1 + xi * e1) - (le0 + xi * e0);
            let (dyz, dn) = (d.y.hypot(d.z), d.norm());
            let cos = dyz / dn;
            let b_cos = inv_s * 0.28 * t / cos;
            let gd = (Vec3::new(0.0, d.y, d.z) / (dyz * dn) - d * (dyz / (dn * dn * dn))) * b_cos;
            let (le0i, te0i, le1i, te1i) = (j, nc * nn + j, j + 1, nc * nn + j + 1);
            vertices[te0i] += g0 - gdq * 0.25 - gd * xi;
            vertices[le0i] += -g0 - gdq * 0.75 - gd * (1.0 - xi);
            vertices[te1i] += g1 + gdq * 0.25 + gd * xi;
            vertices[le1i] += -g1 + gdq * 0.75 + gd * (1.0 - xi);
        }
        Ok(ViscousDragGradient {
            value,
            vertices,
            speed,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand calculation (values worked out step by step in the comments) for one strip:
    /// c = 1 m, S = 10 m², t/c = 0.12, (x/c)_m = 0.3, Λ_m = 0, ρ = 1.225, V = 50 m/s,
    /// μ = 1.7894e-5 Pa s, M = 0.15, x_tr/c = 0.1, S_ref = 10 m².
    #[test]
    fn viscous_drag_matches_hand_calculation() {
        let (rho, v, mu, m): (f64, f64, f64, f64) = (1.225, 50.0, 1.7894e-5, 0.15);
        let re_c = rho * v * 1.0 / mu; // 3.422935e6
        let re_tr = 0.1 * re_c; // 3.422935e5
        // Laminar: 1.328/sqrt(3.422935e5) = 1.328/585.0585 = 2.269858e-3.
        let cf_lam = laminar_skin_friction(re_tr);
        assert!((cf_lam / 2.269858e-3 - 1.0).abs() < 1e-6, "{cf_lam}");
        // (1 + 0.144·0.15²)^0.65 = 1.003240^0.65 = 1.002105;
        // log10(3.422935e6) = 6.534399, 6.534399^2.58 = 126.8325 → Cf_t = 0.455/(126.8325·1.002105)
        // = 3.579874e-3.
        let cf_t = turbulent_skin_friction(re_c, m);
        assert!((cf_t / 3.579874e-3 - 1.0).abs() < 1e-6, "{cf_t}");
        // log10(3.422935e5) = 5.534399, ^2.58 = 82.62695 → Cf_t(Re_tr) = 5.495112e-3.
        let cf_t2 = turbulent_skin_friction(re_tr, m);
        assert!((cf_t2 / 5.495112e-3 - 1.0).abs() < 1e-6, "{cf_t2}");
        // Mixed: 0.1·2.269858e-3 + 3.579874e-3 − 0.1·5.495112e-3 = 3.257349e-3.
        let cf = mixed_skin_friction(re_c, 0.1, m);
        assert!((cf / 3.257349e-3 - 1.0).abs() < 1e-6, "{cf}");
        // FF = (1 + 0.6/0.3·0.12 + 100·0.12⁴)(1.34·0.15^0.18·cos⁰·²⁸0) = 1.260736·0.952360
        //    = 1.200675.
        let ff = form_factor(0.12, 0.3, 0.0, m);
        assert!((ff / 1.200675 - 1.0).abs() < 1e-6, "{ff}");
        // S_wet = 2(1 + 0.2·0.12)·10 m² = 20.48 m²; CD_v = 3.257349e-3·1.200675·20.48/10 = 8.009761e-3.
        let strips = [ViscousStrip {
            chord: 1.0,
            area: 10.0,
            thickness_to_chord: 0.12,
            max_thickness_position: 0.3,
            sweep: 0.0,
        }];
        let tr = SkinFriction {
            transition_x_over_c: 0.1,
            form_factor_mach: FormFactorMach::Raymer,
        };
        let cd = viscous_drag_coefficient(&strips, v, rho, mu, m, &tr, 10.0).unwrap();
        assert!((cd / 8.009761e-3 - 1.0).abs() < 1e-6, "{cd}");
        // Limits of the mixed model: fully laminar and fully turbulent.
        assert_eq!(
            mixed_skin_friction(re_c, 1.0, m),
            laminar_skin_friction(re_c)
        );
        assert_eq!(mixed_skin_friction(re_c, 0.0, m), cf_t);
        // Sweep: cos^0.28(30°) = 0.866025^0.28 = 0.960516 scales FF.
        let ffs = form_factor(0.12, 0.3, 30f64.to_radians(), m);
        assert!((ffs / ff / 0.960516 - 1.0).abs() < 1e-5, "{}", ffs / ff);
    }

    #[test]
    fn viscous_bad_input_is_an_error() {
        let strips = [ViscousStrip {
            chord: 1.0,
            area: 1.0,
            thickness_to_chord: 0.12,
            max_thickness_position: 0.3,
            sweep: 0.0,
        }];
        let tr = SkinFriction {
            transition_x_over_c: 0.05,
            form_factor_mach: FormFactorMach::Raymer,
        };
        assert!(viscous_drag_coefficient(&strips, f64::NAN, 1.2, 1.8e-5, 0.2, &tr, 1.0).is_err());
        assert!(viscous_drag_coefficient(&strips, 50.0, 1.2, 1.8e-5, 0.0, &tr, 1.0).is_err());
        assert!(
            viscous_drag_coefficient(
                &strips,
                50.0,
                1.2,
                1.8e-5,
                0.2,
                &SkinFriction {
                    transition_x_over_c: 1.5,
                    form_factor_mach: FormFactorMach::Raymer,
                },
                1.0
            )
            .is_err()
        );
        let bad = [ViscousStrip {
            chord: 0.0,
            ..strips[0]
        }];
        assert!(viscous_drag_coefficient(&bad, 50.0, 1.2, 1.8e-5, 0.2, &tr, 1.0).is_err());
    }
}
