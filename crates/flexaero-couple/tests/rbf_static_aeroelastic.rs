//! The RBF transfer inside a real coupled loop: vortex lattice on a 25-column half-wing mesh,
//! a 7-node cantilever tube, the serial staggered and Gauss–Seidel/Aitken solvers.

use flexaero_aero::samples::WingSpec;
use flexaero_aero::{FreeStream, PanelForces, VlmSettings, VortexLatticeSolver};
use flexaero_core::Vec3;
use flexaero_couple::fixed_point::{
    FixedPointMap, solve_gauss_seidel_aitken, solve_serial_staggered,
};
use flexaero_couple::transfer::{Transfer, TransferKind};
use flexaero_couple::{CoupleError, CouplingMethod, CouplingSettings};
use flexaero_geom::SurfaceMesh;
use flexaero_struct::samples::cantilever_tube;
use flexaero_struct::{
    IsotropicMaterial, LinearBeamSolver, NodalDisplacements, NodalLoads, TubeSection,
};

/// One pass: deform through the transfer, solve the lattice, Hᵀ the panel forces, solve the
/// beam. Keeps the last panel forces and nodal loads for the conservation check.
struct Loop<T: Transfer> {
    transfer: T,
    beam: LinearBeamSolver,
    vlm: VortexLatticeSolver,
    flow: FreeStream,
    last: Option<(PanelForces, NodalLoads)>,
}

impl<T: Transfer> FixedPointMap for Loop<T> {
    type Error = CoupleError;
    fn apply(&mut self, u: &[f64]) -> Result<Vec<f64>, CoupleError> {
        let mesh: SurfaceMesh = self.transfer.deform(&NodalDisplacements::from_vector(u));
        let sol = self.vlm.solve(&[mesh], &self.flow)?;
        let forces = sol.surfaces[0].forces.clone();
        let loads = self.transfer.loads(&forces);
        let d = self.beam.solve(&loads)?;
        self.last = Some((forces, loads));
        Ok(d.to_vector())
    }
}

/// A rectangular half wing of aspect ratio 8 (chord 1 m, half span 4 m, 24 × 4 panels), a
/// clamped aluminium tube along its 35 % chord line with `n_elements` elements, 50 m/s at 5°.
fn setup(
    n_elements: usize,
    kind: TransferKind,
) -> Loop<flexaero_couple::transfer::SurfaceTransfer> {
    let mesh = WingSpec::rectangular(8.0, 24, 4).half_mesh();
    let beam = cantilever_tube(
        n_elements,
        Vec3::new(0.35, 0.0, 0.0),
        Vec3::y(),
        4.0,
        Vec3::x(),
        TubeSection {
            outer_radius: 0.05,
            wall_thickness: 0.005,
        },
        IsotropicMaterial::aluminium_7075(),
    );
    // The rigid link needs one beam node per mesh column (24 elements); the RBF takes any.
    let transfer = kind.build(&mesh, &beam.nodes).unwrap();
    Loop {
        transfer,
        beam: LinearBeamSolver::new(&beam).unwrap(),
        vlm: VortexLatticeSolver::new(VlmSettings::default()),
        flow: FreeStream::from_angles(50.0, 5f64.to_radians(), 0.0, 1.225, 0.0),
        last: None,
    }
}

#[test]
fn rbf_coupled_wing_converges_conserves_load_and_agrees_with_the_rigid_link() {
    let rbf = TransferKind::Rbf {
        support_radius_m: 5.0,
    };
    let settings = CouplingSettings {
        method: CouplingMethod::SerialStaggered,
        tolerance: 1e-9,
        max_iterations: 200,
        ..Default::default()
    };
    let mut serial_loop = setup(6, rbf);
    let n = 6 * 7;
    let serial = solve_serial_staggered(&mut serial_loop, &vec![0.0; n], &settings).unwrap();
    assert!(serial.status.is_converged(), "{:?}", serial.status);
    let mut aitken_loop = setup(6, rbf);
    let aitken = solve_gauss_seidel_aitken(
        &mut aitken_loop,
        &vec![0.0; n],
        &CouplingSettings {
            tolerance: 1e-9,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(aitken.status.is_converged(), "{:?}", aitken.status);
    // Same equilibrium: both stop at a relative step of 1e-9 on a contracting loop.
    let scale = serial.u.iter().map(|x| x.abs()).fold(0.0, f64::max);
    for (a, b) in serial.u.iter().zip(&aitken.u) {
        assert!((a - b).abs() < 1e-7 * scale, "{a} vs {b}");
    }
    assert!(
        serial.evaluations >= aitken.evaluations,
        "{} vs {}",
        serial.evaluations,
        aitken.evaluations
    );

    // Hᵀ preserves the resultant: Σ nodal forces = Σ panel forces, to round-off.
    let (forces, loads) = serial_loop.last.take().unwrap();
    let total_aero: Vec3 = forces.force.iter().sum();
    let total_nodes: Vec3 = loads.force.iter().sum();
    assert!((total_aero - total_nodes).norm() < 1e-10 * total_aero.norm());
    assert!(total_aero.z > 0.0);

    // The same wing with a 24-element beam, one node per mesh column, and the rigid link.
    // Tip bending of the two models: they differ by the RBF interpolation of the deflected
    // shape between 7 nodes (≈ 1.3 % of the tip motion at R = 5 m, unit test
    // `bending_and_twist_reach_a_non_matching_mesh`) and by where each scheme puts the load
    // on the beam. Measured: 0.1471 m vs 0.1477 m (0.42 %); bound 1 %.
    let mut rigid_loop = setup(24, TransferKind::RigidLink);
    let rigid = solve_serial_staggered(&mut rigid_loop, &vec![0.0; 6 * 25], &settings).unwrap();
    assert!(rigid.status.is_converged());
    let tip_rbf = serial.u[6 * 6 + 2];
    let tip_rigid = rigid.u[6 * 24 + 2];
    assert!(tip_rbf > 0.0);
    assert!(
        (tip_rbf - tip_rigid).abs() < 0.01 * tip_rigid.abs(),
        "tip deflection RBF {tip_rbf} vs rigid link {tip_rigid}"
    );
}
