//! The static aeroelastic problem on one joined vehicle structure (a wing and a tail on a
//! fuselage beam) and in residual form: R_s(q) = K q − f(q) vanishes at the equilibrium the
//! fixed-point and Newton–Krylov solvers find; equilibrium of the whole structure; rigid-joint
//! kinematics; a joined structure of one beam is the separate model, bit for bit.

use flexaero_aero::samples::WingSpec;
use flexaero_aero::{FreeStream, VlmSettings};
use flexaero_core::Vec3;
use flexaero_couple::transfer::{SurfaceTransfer, TransferKind};
use flexaero_couple::{
    AeroelasticConfiguration, CouplingMethod, CouplingSettings, FlexibleSurface, JoinedStructure,
    StaticAeroelastic, StaticLoadCase,
};
use flexaero_geom::SurfaceMesh;
use flexaero_struct::beam::ReliefMethod;
use flexaero_struct::samples::cantilever_tube;
use flexaero_struct::{
    BeamElement, BeamModel, IsotropicMaterial, Joint, MassModel, NodalLoads, PointMass, Support,
    TubeSection,
};

fn tube(outer_radius: f64) -> TubeSection {
    TubeSection {
        outer_radius,
        wall_thickness: 0.1 * outer_radius,
    }
}

/// A half-span lifting surface of aspect ratio `ar` (chord `chord`) with its leading-edge
/// root at `origin`, and its tube along the 35 % chord line (one node per mesh column).
fn surface(
    index: usize,
    ar: f64,
    chord: f64,
    origin: Vec3,
    radius: f64,
) -> (SurfaceMesh, FlexibleSurface) {
    let mut mesh = WingSpec::rectangular(ar, 12, 3).half_mesh();
    for v in &mut mesh.vertices {
        *v = origin + *v * chord;
    }
    let half_span = 0.5 * ar * chord;
    let beam = cantilever_tube(
        12,
        origin + Vec3::new(0.35 * chord, 0.0, 0.0),
        Vec3::y(),
        half_span,
        Vec3::x(),
        tube(radius),
        IsotropicMaterial::aluminium_7075(),
    );
    let transfer = TransferKind::RigidLink.build(&mesh, &beam.nodes).unwrap();
    let n = beam.nodes.len();
    (
        mesh,
        FlexibleSurface {
            surface: index,
            beam,
            transfer,
            weight: true,
            masses: MassModel::default(),
            applied_loads: NodalLoads::zeros(n),
        },
    )
}

/// Wing (AR 8, chord 1 m) and tail (AR 4, chord 0.5 m, 4 m aft, 0.3 m up) on a fuselage tube
/// along x at z = −0.2 m, its node under the wing's spar clamped; both surface roots rigidly
/// joined to fuselage nodes with offsets; a 40 kg payload on the fuselage.
fn vehicle() -> AeroelasticConfiguration<SurfaceMesh, SurfaceTransfer, BeamElement> {
    let (wing_mesh, wing) = surface(0, 8.0, 1.0, Vec3::zeros(), 0.05);
    let (tail_mesh, tail) = surface(1, 4.0, 0.5, Vec3::new(4.0, 0.0, 0.3), 0.03);
    let mut nodes = wing.beam.nodes.clone();
    let tail_first = nodes.len();
    nodes.extend(tail.beam.nodes.iter().copied());
    let fuselage_first = nodes.len();
    let n_fuselage = 9;
    nodes.extend((0..n_fuselage).map(|i| Vec3::new(0.35 + 0.5 * i as f64, 0.0, -0.2)));
    let material = IsotropicMaterial::aluminium_7075();
    let mut elements = Vec::new();
    let renumber = |e: &BeamElement, first: usize| BeamElement {
        nodes: [e.nodes[0] + first, e.nodes[1] + first],
        ..*e
    };
    elements.extend(wing.beam.elements.iter().map(|e| renumber(e, 0)));
    elements.extend(tail.beam.elements.iter().map(|e| renumber(e, tail_first)));
    elements.extend((0..n_fuselage - 1).map(|i| BeamElement {
        nodes: [fuselage_first + i, fuselage_first + i + 1],
        section: tube(0.08),
        material,
        orientation: Vec3::z(),
    }));
    let model = BeamModel {
        nodes,
        elements,
        support: Support::Clamped {
            node: fuselage_first,
        },
        joints: vec![
            Joint::rigid(fuselage_first, 0),
            // The tail spar's root at x = 4.175 m: the fuselage's last node (x = 4.35 m).
            Joint::rigid(fuselage_first + n_fuselage - 1, tail_first),
        ],
    };
    let n = model.nodes.len();
    AeroelasticConfiguration {
        meshes: vec![wing_mesh, tail_mesh],
        flexible: vec![wing, tail],
        joined: Some(JoinedStructure {
            model,
            surface_nodes: vec![0, tail_first],
            weight: true,
            masses: MassModel {
                point_masses: vec![PointMass::at_node(fuselage_first + 4, 40.0)],
                nonstructural_per_length: Vec::new(),
            },
            applied_loads: NodalLoads::zeros(n),
            inertia_relief: ReliefMethod::Direct,
        }),
    }
}

fn load_case() -> StaticLoadCase {
    StaticLoadCase {
        free_stream: FreeStream::from_angles(40.0, 4f64.to_radians(), 0.0, 1.225, 0.0),
        gravity: Vec3::new(0.0, 0.0, -9.80665),
    }
}

fn settings(method: CouplingMethod) -> CouplingSettings {
    CouplingSettings {
        method,
        tolerance: 1e-11,
        max_iterations: 200,
        ..Default::default()
    }
}

#[test]
fn the_joined_vehicle_is_in_equilibrium_and_its_structural_residual_vanishes() {
    let config = vehicle();
    let joined = config.joined.clone().unwrap();
    let mut solver = StaticAeroelastic::new(
        config,
        VlmSettings::default(),
        settings(CouplingMethod::GaussSeidelAitken),
    )
    .unwrap();
    let load = load_case();
    let solution = solver.solve(&load).unwrap();
    assert!(solution.status.is_converged(), "{:?}", solution.status);
    let (loads, u) = solution.joined.clone().unwrap();

    // Rigid joints: each surface root moves with the rigid body of its fuselage node.
    for joint in &joined.model.joints {
        let [a, b] = joint.nodes;
        let r = joined.model.nodes[b] - joined.model.nodes[a];
        let expected = u.translation[a] + u.rotation[a].cross(&r);
        assert!((u.translation[b] - expected).norm() < 1e-14);
        assert_eq!(u.rotation[a], u.rotation[b]);
    }
    // The surfaces' displacements are the joined ones at their nodes.
    let tail_first = joined.surface_nodes[1];
    assert_eq!(
        solution.displacements[1].translation[0],
        u.translation[tail_first]
    );

    // Equilibrium of the whole structure: the clamp's reaction balances lift and weight.
    let beam = flexaero_struct::LinearBeamSolver::new(&joined.model).unwrap();
    let reactions = beam.reactions(&loads, &u);
    let support = joined.model.support.node().unwrap();
    let at = joined.model.nodes[support];
    let (f, m) = loads.resultant(&joined.model.nodes, &at);
    let (rf, rm) = reactions.resultant(&joined.model.nodes, &at);
    let lift = f.z.abs();
    assert!(lift > 100.0, "lift + weight {f:?}");
    assert!((f + rf).norm() < 1e-8 * lift, "{:?}", f + rf);
    assert!((m + rm).norm() < 1e-8 * lift * 4.0, "{:?}", m + rm);
    // The fuselage's nodes carry its weight and the payload's, nothing else; the loads less
    // the weight are the aerodynamic loads, on the surfaces' nodes only.
    let g = load.gravity;
    let mut weight = joined.model.gravity_loads(g);
    weight += &joined.masses.body_force_loads(&joined.model, g);
    let first_fuselage = joined.model.support.node().unwrap();
    for i in first_fuselage..joined.model.nodes.len() {
        assert!((loads.force[i] - weight.force[i]).norm() < 1e-12 * lift);
    }
    let (w, _) = weight.resultant(&joined.model.nodes, &at);
    assert!((w.z + (joined.model.mass() + 40.0) * 9.80665).abs() < 1e-9 * w.z.abs());

    // Residual form: R_s(q*) = Tᵀ (K q* − f(q*)) vanishes to the coupling tolerance.
    let q = u.to_vector();
    let residual = solver.structural_residual(&load, &q).unwrap();
    let f_norm = solver
        .structural_loads(&load, &q)
        .unwrap()
        .iter()
        .map(|x| x * x)
        .sum::<f64>()
        .sqrt();
    let r_norm = residual.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!(r_norm < 1e-8 * f_norm, "|R| = {r_norm:e}, |f| = {f_norm:e}");
    // G(q) = K⁻¹ f(q) is the fixed-point map: at the equilibrium it returns q.
    let f = solver.structural_loads(&load, &q).unwrap();
    let g = solver.solve_structure(&f).unwrap();
    let scale = q.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    for (a, b) in g.iter().zip(&q) {
        assert!((a - b).abs() < 1e-9 * scale);
    }
    // Away from it the residual does not vanish.
    let half: Vec<f64> = q.iter().map(|x| 0.5 * x).collect();
    let r_half = solver.structural_residual(&load, &half).unwrap();
    assert!(r_half.iter().map(|x| x * x).sum::<f64>().sqrt() > 1e-3 * f_norm);
}

#[test]
fn newton_krylov_reaches_the_same_joined_equilibrium() {
    let load = load_case();
    let solve = |method| {
        StaticAeroelastic::new(vehicle(), VlmSettings::default(), settings(method))
            .unwrap()
            .solve(&load)
            .unwrap()
    };
    let aitken = solve(CouplingMethod::GaussSeidelAitken);
    let newton = solve(CouplingMethod::NewtonKrylov);
    assert!(newton.status.is_converged(), "{:?}", newton.status);
    let (a, b) = (
        aitken.joined.unwrap().1.to_vector(),
        newton.joined.unwrap().1.to_vector(),
    );
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-8 * scale, "{x} vs {y}");
    }
}

#[test]
fn a_joined_structure_of_one_beam_is_the_separate_model_bit_for_bit() {
    let (mesh, wing) = surface(0, 8.0, 1.0, Vec3::zeros(), 0.05);
    let separate = AeroelasticConfiguration {
        meshes: vec![mesh],
        flexible: vec![wing.clone()],
        joined: None,
    };
    let n = wing.beam.nodes.len();
    let joined = AeroelasticConfiguration {
        joined: Some(JoinedStructure {
            model: wing.beam.clone(),
            surface_nodes: vec![0],
            weight: true,
            masses: MassModel::default(),
            applied_loads: NodalLoads::zeros(n),
            inertia_relief: ReliefMethod::Direct,
        }),
        ..separate.clone()
    };
    let load = load_case();
    let run = |c| {
        StaticAeroelastic::new(
            c,
            VlmSettings::default(),
            settings(CouplingMethod::GaussSeidelAitken),
        )
        .unwrap()
        .solve(&load)
        .unwrap()
    };
    let (a, b) = (run(separate), run(joined));
    assert_eq!(a.displacements, b.displacements);
    assert_eq!(a.loads, b.loads);
    assert_eq!(a.residual_history, b.residual_history);
    // A joined structure that does not hold the surface's beam is refused.
    let (mesh, wing) = surface(0, 8.0, 1.0, Vec3::zeros(), 0.05);
    let mut bad = AeroelasticConfiguration {
        meshes: vec![mesh],
        flexible: vec![wing.clone()],
        joined: Some(JoinedStructure {
            model: wing.beam.clone(),
            surface_nodes: vec![1],
            weight: true,
            masses: MassModel::default(),
            applied_loads: NodalLoads::zeros(n),
            inertia_relief: ReliefMethod::Direct,
        }),
    };
    let e = StaticAeroelastic::new(
        bad.clone(),
        VlmSettings::default(),
        settings(CouplingMethod::GaussSeidelAitken),
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("not nodes 1.."), "{e}");
    bad.joined.as_mut().unwrap().surface_nodes = vec![];
    assert!(
        StaticAeroelastic::new(
            bad,
            VlmSettings::default(),
            settings(CouplingMethod::GaussSeidelAitken)
        )
        .is_err()
    );
}
