//! The reduction of a coupled static solution to the quantities engineers read:
//! coefficients, the drag breakdown, stresses, failure, mass, tip deflection and twist
//! ([`StaticSummary`]) and the spanwise table ([`SpanwiseRow`]).
//!
//! Both aerodynamic models reduce through the same functions: the strip viscous drag is
//! evaluated on the deformed camber meshes ([`flexaero_aero::viscous::MeshViscousDrag`], the
//! function the adjoint differentiates; for the panel method the camber mesh of the deformed
//! thick wing), the structural functions on the beams of the vehicle.

use flexaero_aero::viscous::ViscousFlow;
use flexaero_aero::{AeroCoefficients, StripLoad};
use flexaero_core::Vec3;
use flexaero_couple::{CouplingStatus, StaticAeroelasticSolution};
use flexaero_geom::SurfaceMesh;
use flexaero_geom::thick_wing::camber_of_thick;
use flexaero_struct::box_beam::box_element_failure;
use flexaero_struct::{
    NodalDisplacements, NodalLoads, element_stresses, failure_values, ks_failure,
    thickness_radius_margins,
};
use serde::Serialize;

use super::{CoupledSolution, PanelCoupledSolution, StaticResult};
use crate::FlexaeroError;
use crate::vehicle::{FlightCondition, StructureSections, Vehicle};

/// Scalars of one static aeroelastic analysis (`summary.json`). SI units unless a name says
/// otherwise; forces and masses are for the full vehicle (both halves of a symmetric model).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticSummary {
    /// Case name.
    pub case: String,
    /// Lift coefficient (wind axes).
    #[serde(rename = "CL")]
    pub cl: f64,
    /// Total drag coefficient CDi + CDv.
    #[serde(rename = "CD")]
    pub cd: f64,
    /// Induced drag coefficient (Trefftz plane).
    #[serde(rename = "CDi")]
    pub cdi: f64,
    /// Induced drag coefficient from the near-field Kutta–Joukowski forces.
    #[serde(rename = "CDi_near_field")]
    pub cdi_near_field: f64,
    /// Induced drag coefficient from the Trefftz plane (= CDi).
    #[serde(rename = "CDi_trefftz")]
    pub cdi_trefftz: f64,
    /// Viscous (profile) drag coefficient from strip skin friction and form factors.
    #[serde(rename = "CDv")]
    pub cdv: f64,
    /// Pitching-moment coefficient about the reference point (nose up positive).
    #[serde(rename = "CM")]
    pub cm: f64,
    /// Lift-to-drag ratio CL/CD.
    #[serde(rename = "L_over_D")]
    pub lift_over_drag: f64,
    /// Lift [N].
    #[serde(rename = "lift_N")]
    pub lift: f64,
    /// Drag [N].
    #[serde(rename = "drag_N")]
    pub drag: f64,
    /// Mass of all spars and torsion boxes [kg].
    #[serde(rename = "structural_mass_kg")]
    pub structural_mass: f64,
    /// KS aggregate of the failure values over every element end of every spar and box of the
    /// full vehicle (a mirrored half counts twice; ≤ 0: safe): σ_vm/(σ_y/SF) − 1 for tubes,
    /// the first-ply Tsai–Wu index − 1 for composite boxes (`stress_evaluation`).
    pub failure: f64,
    /// Largest element-end failure value (the KS bound's target).
    pub max_failure: f64,
    /// Largest wall thickness minus outer radius over all elements [m] (≤ 0 feasible).
    #[serde(rename = "thickness_minus_radius_max_m")]
    pub thickness_minus_radius_max: f64,
    /// Vertical displacement of the first flexible surface's tip node [m].
    #[serde(rename = "tip_deflection_m")]
    pub tip_deflection: f64,
    /// Nose-up structural rotation about y at the same tip [deg].
    pub tip_twist_deg: f64,
    /// Passes around the coupled loop (aero + structural solves).
    pub coupling_iterations: usize,
    /// True when the coupled solution converged to a statically stable equilibrium.
    pub converged: bool,
    /// How the coupled solution ended, in words.
    pub status: String,
    /// Relative displacement residual at each coupling iteration.
    pub residual_history: Vec<f64>,
    /// True airspeed [m/s].
    #[serde(rename = "speed_m_s")]
    pub speed: f64,
    /// Angle of attack [deg].
    pub alpha_deg: f64,
    /// Altitude [m].
    #[serde(rename = "altitude_m")]
    pub altitude: f64,
    /// Air density [kg/m³].
    #[serde(rename = "density_kg_m3")]
    pub density: f64,
    /// Mach number.
    pub mach: f64,
    /// Dynamic pressure [Pa].
    #[serde(rename = "dynamic_pressure_Pa")]
    pub dynamic_pressure: f64,
    /// Reference area [m²].
    #[serde(rename = "reference_area_m2")]
    pub reference_area: f64,
    /// Aspect ratio of the first surface b²/S (of the reference values for bodies only).
    pub aspect_ratio: f64,
    /// Panel method only: pressure-drag coefficient from integrating C_p over the surface
    /// (induced drag plus discretisation error; `CDi_near_field` holds the same value).
    #[serde(rename = "CD_pressure", skip_serializing_if = "Option::is_none")]
    pub cd_pressure: Option<f64>,
    /// Panel method only: body panels of the modelled meshes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub n_panels: Option<usize>,
    /// Panel method only: net pressure force coefficient |F|/(q S) (zero for a closed body in
    /// potential flow: d'Alembert's paradox).
    #[serde(rename = "CF_net", skip_serializing_if = "Option::is_none")]
    pub cf_net: Option<f64>,
    /// Downforce −L [N] (full vehicle), reported when a surface is `inverted`; ≥ 0 when the
    /// wing presses down (CL < 0 with lift positive up, along +z for zero angle of attack).
    #[serde(rename = "downforce_N", skip_serializing_if = "Option::is_none")]
    pub downforce: Option<f64>,
    /// Present for a joined vehicle structure (`[[beam]]`, `[[joint]]`): its mass properties,
    /// displacements and support reaction.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vehicle_structure: Option<VehicleStructureSummary>,
    /// Present for models with composite boxes: says how their failure is judged (first-ply
    /// Tsai–Wu by the omni envelope) and that `thickness_minus_radius_max` covers the tubes
    /// only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stress_evaluation: Option<String>,
}

/// The joined vehicle structure in the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VehicleStructureSummary {
    /// Mass of every component with its point and non-structural masses [kg].
    pub mass_kg: f64,
    /// Centre of gravity of that mass [m] (undeformed).
    pub centre_of_gravity_m: [f64; 3],
    /// Inertia tensor about the centre of gravity [kg m²], rows.
    pub inertia_kg_m2: [[f64; 3]; 3],
    /// Force [N] the support exerts on a clamped structure (global axes): it balances the air
    /// loads and the weight.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub support_reaction_force_n: Option<[f64; 3]>,
    /// The reaction moment [N m] about the support node.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub support_reaction_moment_n_m: Option<[f64; 3]>,
    /// A free structure's (inertia relief): the acceleration of its centre of mass [m/s²],
    /// global axes — (ΣF)/m of the air loads and the weight.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub acceleration_m_s2: Option<[f64; 3]>,
    /// A free structure's angular acceleration [rad/s²], global axes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub angular_acceleration_rad_s2: Option<[f64; 3]>,
    /// Largest displacement of each component [m], in component order.
    pub components: Vec<ComponentDisplacement>,
}

/// The largest displacement of one component of the joined structure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComponentDisplacement {
    /// The component (a surface's or a beam's name).
    pub name: String,
    /// Largest |u| over its nodes [m].
    pub max_displacement_m: f64,
    /// Largest |θ| over its nodes [deg].
    pub max_rotation_deg: f64,
}

/// The vehicle-structure block of a joined solution: mass properties from the consistent
/// mass matrix (Φᵀ M Φ), the support reaction R = K u − f at the support node.
fn vehicle_structure_summary(
    vehicle: &Vehicle,
    joined: Option<&(NodalLoads, NodalDisplacements)>,
    acceleration: Option<&flexaero_struct::beam::RigidAcceleration>,
) -> Result<Option<VehicleStructureSummary>, FlexaeroError> {
    let (Some(structure), Some((loads, u))) = (&vehicle.lattice.joined, joined) else {
        return Ok(None);
    };
    let model = &structure.model;
    let props = flexaero_struct::MassProperties::of(model, &structure.masses);
    let v3 = |v: Vec3| [v.x, v.y, v.z];
    let reaction = if model.support == flexaero_struct::Support::Free {
        None
    } else {
        let solver = flexaero_struct::LinearBeamSolver::new(model).map_err(|source| {
            FlexaeroError::Structure {
                surface: "vehicle structure".into(),
                source,
            }
        })?;
        let reactions = solver.reactions(loads, u);
        let at = model.nodes[solver.support_node()];
        Some(reactions.resultant(&model.nodes, &at))
    };
    let components = vehicle
        .components
        .iter()
        .map(|c| ComponentDisplacement {
            name: c.name.clone(),
            max_displacement_m: c
                .nodes()
                .map(|i| u.translation[i].norm())
                .fold(0.0, f64::max),
            max_rotation_deg: c
                .nodes()
                .map(|i| u.rotation[i].norm())
                .fold(0.0, f64::max)
                .to_degrees(),
        })
        .collect();
    let inertia = props.inertia;
    Ok(Some(VehicleStructureSummary {
        mass_kg: props.mass,
        centre_of_gravity_m: v3(props.centre_of_gravity),
        inertia_kg_m2: [0, 1, 2].map(|r| [0, 1, 2].map(|c| inertia[(r, c)])),
        support_reaction_force_n: reaction.map(|(f, _)| v3(f)),
        support_reaction_moment_n_m: reaction.map(|(_, m)| v3(m)),
        acceleration_m_s2: acceleration.map(|a| v3(a.linear)),
        angular_acceleration_rad_s2: acceleration.map(|a| v3(a.angular)),
        components,
    }))
}

/// The `stress_evaluation` note of a model with composite-box structures.
pub const COMPOSITE_FAILURE_MODEL: &str = "composite boxes: first-ply failure, Tsai-Wu \
     (Tsai & Hahn 1980) by the omni envelope of the ply material (Tsai & Melo 2014: the worst \
     index over every fibre angle, an upper bound for any stacking with the skin's lamination \
     parameters), at both ends of every element; failure = index - 1 (<= 0 safe), as for the \
     tubes' von Mises value; isotropic spar webs are not rated; thickness_minus_radius_max \
     covers tubular spars only";

/// One spanwise strip (panel column) and its spar element (`spanwise.csv`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpanwiseRow {
    /// Surface name.
    pub surface: String,
    /// Strip centre y [m].
    pub y_m: f64,
    /// Strip chord [m].
    pub chord_m: f64,
    /// Sectional lift coefficient cl = l'/(q c).
    pub cl: f64,
    /// Lift per unit span l' [N/m].
    pub lift_per_span_n_m: f64,
    /// Mean vertical displacement of the strip's two beam nodes [m] (0 if rigid).
    pub deflection_m: f64,
    /// Mean nose-up structural rotation of the two nodes [deg] (0 if rigid).
    pub twist_deg: f64,
    /// Largest von Mises stress of the strip's spar element [Pa] (0 if rigid).
    pub von_mises_pa: f64,
    /// Largest failure value of the element: σ_vm/(σ_y/SF) − 1 (tube) or the first-ply
    /// Tsai–Wu index − 1 (composite box); −∞ if rigid or unrated.
    pub failure: f64,
    /// Spar outer radius [m].
    pub spar_radius_m: f64,
    /// Spar wall thickness [m].
    pub spar_wall_thickness_m: f64,
}

/// Reduces a vortex-lattice coupled solution to the summary and the spanwise table.
pub fn reduce_vlm(
    vehicle: &Vehicle,
    flight: &FlightCondition,
    solution: StaticAeroelasticSolution,
) -> Result<StaticResult, FlexaeroError> {
    let coefficients = solution
        .aero
        .coefficients(&flight.free_stream, &vehicle.reference);
    let strips: Vec<&[StripLoad]> = solution
        .aero
        .surfaces
        .iter()
        .map(|s| s.strips.as_slice())
        .collect();
    let n = vehicle.surfaces.len();
    let viscous_cd = viscous_drag_coefficient(vehicle, flight, &solution.meshes[..n])?;
    let aero = AeroPart {
        coefficients,
        lift: solution.aero.lift,
        strips: &strips,
        cd_pressure: None,
        n_panels: None,
        cf_net: None,
        viscous_cd,
    };
    let (summary, spanwise) = reduce_parts(
        vehicle,
        flight,
        &aero,
        &solution.status,
        &solution.displacements,
        &solution.residual_history,
        solution.loop_evaluations,
    )?;
    let summary = StaticSummary {
        vehicle_structure: vehicle_structure_summary(
            vehicle,
            solution.joined.as_ref(),
            solution.acceleration.as_ref(),
        )?,
        ..summary
    };
    Ok(StaticResult {
        summary,
        spanwise,
        solution: CoupledSolution::Vlm(solution),
    })
}

/// C_D,v of the strip viscous estimate on the deformed camber meshes of every surface
/// ([`Vehicle::viscous_drag_model`]), on the vehicle's reference area; 0 without a viscous
/// model.
pub fn viscous_drag_coefficient(
    vehicle: &Vehicle,
    flight: &FlightCondition,
    meshes: &[SurfaceMesh],
) -> Result<f64, FlexaeroError> {
    if vehicle.viscous.is_none() {
        return Ok(0.0);
    }
    let flow = ViscousFlow {
        speed: flight.speed,
        density: flight.atmosphere.density,
        viscosity: flight.atmosphere.dynamic_viscosity,
        speed_of_sound: flight.atmosphere.speed_of_sound,
    };
    let mut d_over_q = 0.0;
    for (k, mesh) in meshes.iter().enumerate() {
        if let Some(model) = vehicle.viscous_drag_model(k)? {
            d_over_q += model.drag_coefficient(&mesh.vertices, &flow)?;
        }
    }
    Ok(d_over_q / vehicle.reference.area)
}

/// The deformed camber meshes of a panel solution's thick surfaces (the mean of their upper
/// and lower nodes, [`camber_of_thick`]).
pub fn panel_camber_meshes(vehicle: &Vehicle, solution: &PanelCoupledSolution) -> Vec<SurfaceMesh> {
    vehicle
        .lattice
        .meshes
        .iter()
        .zip(&solution.meshes)
        .map(|(camber, thick)| camber_of_thick(camber, thick).unwrap_or_else(|| camber.clone()))
        .collect()
}

/// Reduces a panel-method coupled solution: coefficients from pressure integration (CL, CM,
/// pressure drag) and the Trefftz plane (CDi), sectional loads of the thick surfaces, the
/// viscous estimate on their deformed camber meshes.
pub fn reduce_panel(
    vehicle: &Vehicle,
    flight: &FlightCondition,
    solution: PanelCoupledSolution,
) -> Result<StaticResult, FlexaeroError> {
    let coefficients = solution
        .aero
        .coefficients(&flight.free_stream, &vehicle.reference);
    let n_surfaces = vehicle.panel.as_ref().map_or(0, |p| p.n_surfaces);
    let strips: Vec<&[StripLoad]> = solution.aero.surfaces[..n_surfaces]
        .iter()
        .map(|s| s.strips.as_slice())
        .collect();
    let qs = flight.dynamic_pressure * vehicle.reference.area;
    let viscous_cd =
        viscous_drag_coefficient(vehicle, flight, &panel_camber_meshes(vehicle, &solution))?;
    let aero = AeroPart {
        coefficients,
        lift: solution.aero.lift,
        strips: &strips,
        cd_pressure: Some(coefficients.cdi_near_field),
        n_panels: Some(solution.aero.stats.n_panels),
        cf_net: Some(solution.aero.force.norm() / qs),
        viscous_cd,
    };
    let (summary, spanwise) = reduce_parts(
        vehicle,
        flight,
        &aero,
        &solution.status,
        &solution.displacements,
        &solution.residual_history,
        solution.loop_evaluations,
    )?;
    Ok(StaticResult {
        summary,
        spanwise,
        solution: CoupledSolution::Panel(solution),
    })
}

/// The aerodynamic quantities the reduction needs, from either model.
struct AeroPart<'a> {
    coefficients: AeroCoefficients,
    lift: f64,
    /// Strip loads of each lifting surface, in case order.
    strips: &'a [&'a [StripLoad]],
    cd_pressure: Option<f64>,
    n_panels: Option<usize>,
    cf_net: Option<f64>,
    /// C_D,v of the strip viscous estimate (0 without one).
    viscous_cd: f64,
}

fn reduce_parts(
    vehicle: &Vehicle,
    flight: &FlightCondition,
    aero: &AeroPart<'_>,
    status: &CouplingStatus,
    displacements: &[NodalDisplacements],
    residual_history: &[f64],
    loop_evaluations: usize,
) -> Result<(StaticSummary, Vec<SpanwiseRow>), FlexaeroError> {
    let reference = &vehicle.reference;
    let coefficients = aero.coefficients;
    let cdv = aero.viscous_cd;
    let cd = coefficients.cdi_trefftz + cdv;

    let mut failure_all = Vec::new();
    let mut margins_all = Vec::new();
    let mut structural_mass = 0.0;
    let mut rho_ks = f64::INFINITY;
    // Per structure: the tube stresses (tubes only) and the failure value of every element
    // end, [2e] at nodes[0] and [2e + 1] at nodes[1].
    let mut tube_stresses = Vec::new();
    let mut end_failures = Vec::new();
    let mut composite = false;
    for (k, st) in vehicle.structures.iter().enumerate() {
        let symmetric = vehicle.surfaces[st.surface].definition.symmetric();
        let halves = if symmetric { 2.0 } else { 1.0 };
        // Mass from the beam's sections: tube ρ A, or the box walls and core.
        structural_mass += halves * st.beam.mass();
        let u = &displacements[k];
        let failure = match &st.sections {
            StructureSections::Tube(tube) => {
                let stresses = element_stresses(tube, u);
                let failure = failure_values(tube, &stresses);
                margins_all.extend(thickness_radius_margins(tube));
                tube_stresses.push(Some(stresses));
                failure
            }
            StructureSections::CompositeBox { boxes, strengths } => {
                // A composite box: first-ply failure index − 1 (≤ 0 safe, like the tube's
                // σ_vm/σ_allow − 1), at both ends of every element.
                composite = true;
                tube_stresses.push(None);
                box_element_failure(&st.beam, boxes, strengths, u)
                    .map_err(|source| FlexaeroError::Structure {
                        surface: vehicle.surfaces[st.surface].definition.name().to_string(),
                        source,
                    })?
                    .iter()
                    .flat_map(|ends| ends.map(|index| index - 1.0))
                    .collect()
            }
        };
        // The KS aggregate is of the full vehicle: a mirrored half counts twice. Unrated
        // walls give −∞ and drop out of the aggregate.
        let rated: Vec<f64> = failure.iter().copied().filter(|f| f.is_finite()).collect();
        for _ in 0..if symmetric { 2 } else { 1 } {
            failure_all.extend_from_slice(&rated);
        }
        rho_ks = rho_ks.min(st.rho_ks);
        end_failures.push(failure);
    }
    let (failure, max_failure) = if failure_all.is_empty() {
        (f64::NEG_INFINITY, f64::NEG_INFINITY)
    } else {
        (
            ks_failure(&failure_all, rho_ks),
            failure_all
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let (tip_deflection, tip_twist) = displacements
        .first()
        .map(|u| {
            let tip = u.translation.len() - 1;
            (u.translation[tip].z, u.rotation[tip].y)
        })
        .unwrap_or((0.0, 0.0));

    let mut spanwise = Vec::new();
    for (k, surface) in vehicle.surfaces.iter().enumerate() {
        let Some(strips) = aero.strips.get(k) else {
            continue;
        };
        let structure = vehicle.structures.iter().position(|s| s.surface == k);
        for (j, strip) in strips.iter().enumerate() {
            let mut row = SpanwiseRow {
                surface: surface.definition.name().to_string(),
                y_m: strip.y,
                chord_m: strip.chord,
                cl: strip.cl,
                lift_per_span_n_m: strip.lift_per_span,
                deflection_m: 0.0,
                twist_deg: 0.0,
                von_mises_pa: 0.0,
                failure: f64::NEG_INFINITY,
                spar_radius_m: 0.0,
                spar_wall_thickness_m: 0.0,
            };
            if let Some(s) = structure {
                let u = &displacements[s];
                row.deflection_m = 0.5 * (u.translation[j].z + u.translation[j + 1].z);
                row.twist_deg = (0.5 * (u.rotation[j].y + u.rotation[j + 1].y)).to_degrees();
                let st = &vehicle.structures[s];
                if let Some(f) = end_failures[s].get(2 * j..2 * j + 2) {
                    row.failure = f[0].max(f[1]);
                }
                if let (Some(stresses), Some(tube)) = (&tube_stresses[s], st.tube()) {
                    let element = &tube.elements[j];
                    row.von_mises_pa = stresses[j].von_mises[0].max(stresses[j].von_mises[1]);
                    row.spar_radius_m = element.section.outer_radius;
                    row.spar_wall_thickness_m = element.section.wall_thickness;
                } else if let Some(b) = st.boxes().get(j) {
                    // Composite box: no von Mises stress (0); the "radius" column holds the
                    // half box height and the wall column the skin thickness.
                    row.spar_radius_m = 0.5 * b.height;
                    row.spar_wall_thickness_m = b.top.thickness;
                }
            }
            spanwise.push(row);
        }
    }

    let summary = StaticSummary {
        case: vehicle.name.clone(),
        cl: coefficients.cl,
        cd,
        cdi: coefficients.cdi_trefftz,
        cdi_near_field: coefficients.cdi_near_field,
        cdi_trefftz: coefficients.cdi_trefftz,
        cdv,
        cm: coefficients.cm,
        lift_over_drag: coefficients.cl / cd,
        lift: aero.lift,
        drag: cd * flight.dynamic_pressure * reference.area,
        structural_mass,
        failure,
        max_failure,
        thickness_minus_radius_max: margins_all
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max),
        tip_deflection,
        tip_twist_deg: tip_twist.to_degrees(),
        coupling_iterations: loop_evaluations,
        converged: matches!(status, CouplingStatus::Converged),
        status: status.describe(),
        residual_history: residual_history.to_vec(),
        speed: flight.speed,
        alpha_deg: flight.alpha.to_degrees(),
        altitude: flight.atmosphere.altitude,
        density: flight.atmosphere.density,
        mach: flight.free_stream.mach,
        dynamic_pressure: flight.dynamic_pressure,
        reference_area: reference.area,
        aspect_ratio: vehicle.surfaces.first().map_or_else(
            || reference.span.powi(2) / reference.area,
            |s| s.definition.aspect_ratio(),
        ),
        cd_pressure: aero.cd_pressure,
        n_panels: aero.n_panels,
        cf_net: aero.cf_net,
        downforce: vehicle.has_inverted_surface().then_some(-aero.lift),
        vehicle_structure: None,
        stress_evaluation: composite.then(|| COMPOSITE_FAILURE_MODEL.to_string()),
    };
    Ok((summary, spanwise))
}
