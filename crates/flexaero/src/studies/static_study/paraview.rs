//! The static study's ParaView files: the deformed aero meshes (`aero.vtu`, or the panel
//! method's `surface_cp.vtu`) and the deformed beams (`structure.vtu`).

use flexaero_aero::vlm::forces::pressure_jumps;
use flexaero_struct::box_beam::box_element_failure;
use flexaero_struct::{element_stresses, failure_values};

use crate::analysis::{CoupledSolution, PanelCoupledSolution, StaticResult};
use crate::results::vtk::{DataArray, UnstructuredGrid, VTK_LINE, VTK_QUAD};
use crate::vehicle::{FlightCondition, StructureSections, Vehicle};

/// The deformed aero meshes of every surface (modelled halves) as quad cells with cell data
/// `Gamma` [m²/s], `DeltaCp` = F·n̂/(q A) (pressure jump lower − upper over q; n̂ from the
/// panel corners (i,j), (i,j+1), (i+1,j+1), (i+1,j), upwards on a wing of this mesh ordering)
/// and `surface`, and point data `displacement` [m].
/// A panel-method result gives its [`panel_surface_grid`] instead.
pub fn aero_grid(
    vehicle: &Vehicle,
    flight: &FlightCondition,
    result: &StaticResult,
) -> UnstructuredGrid {
    let solution = match &result.solution {
        CoupledSolution::Vlm(s) => s,
        CoupledSolution::Panel(p) => return panel_surface_grid(vehicle, p),
    };
    let q = flight.dynamic_pressure;
    let mut grid = UnstructuredGrid {
        points: Vec::new(),
        cells: Vec::new(),
        cell_type: VTK_QUAD,
        point_data: Vec::new(),
        cell_data: Vec::new(),
    };
    let (mut displacement, mut gamma, mut dcp, mut surface) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (k, (base, mesh)) in vehicle
        .lattice
        .meshes
        .iter()
        .zip(&solution.meshes)
        .enumerate()
    {
        let offset = grid.points.len();
        let aero = &solution.aero.surfaces[k];
        grid.points
            .extend(mesh.vertices.iter().map(|v| [v.x, v.y, v.z]));
        for (v, v0) in mesh.vertices.iter().zip(&base.vertices) {
            displacement.extend_from_slice((v - v0).as_slice());
        }
        let ns = mesh.n_span_nodes;
        dcp.extend(pressure_jumps(mesh, &aero.forces.force, q));
        for i in 0..mesh.n_chord_panels() {
            for j in 0..mesh.n_span_panels() {
                let ids = [
                    i * ns + j,
                    i * ns + j + 1,
                    (i + 1) * ns + j + 1,
                    (i + 1) * ns + j,
                ];
                gamma.push(aero.gamma[mesh.panel_index(i, j)]);
                surface.push(k as f64);
                grid.cells.push(ids.iter().map(|n| n + offset).collect());
            }
        }
    }
    grid.point_data.push(DataArray {
        name: "displacement".into(),
        components: 3,
        values: displacement,
    });
    grid.cell_data = vec![
        DataArray {
            name: "Gamma".into(),
            components: 1,
            values: gamma,
        },
        DataArray {
            name: "DeltaCp".into(),
            components: 1,
            values: dcp,
        },
        DataArray {
            name: "surface".into(),
            components: 1,
            values: surface,
        },
    ];
    grid
}

/// The deformed panel meshes of a panel-method result (modelled halves; thick surfaces, then
/// bodies) as quadrilateral and triangle cells (`surface_cp.vtu`) with cell data `Cp`
/// (C_p = 1 − (V/V∞)²), `mu` (doublet strength μ = φ \[m²/s\]), `sigma` (source strength
/// σ = −n·V∞ \[m/s\]), `normal` (outward unit normal), `area` \[m²\] and `surface` (mesh index),
/// and point data `displacement` \[m\] (Morino & Kuo, AIAA J. 12(2), 1974; Katz & Plotkin,
/// *Low-Speed Aerodynamics*, 2nd ed., 2001, §12.5).
pub fn panel_surface_grid(vehicle: &Vehicle, solution: &PanelCoupledSolution) -> UnstructuredGrid {
    let mut grid = UnstructuredGrid {
        points: Vec::new(),
        cells: Vec::new(),
        cell_type: VTK_QUAD,
        point_data: Vec::new(),
        cell_data: Vec::new(),
    };
    let bases = vehicle.panel.as_ref().map(|p| &p.coupled.meshes);
    let (mut displacement, mut cp, mut mu, mut sigma, mut normal, mut area, mut surface) = (
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
    );
    for (k, (mesh, aero)) in solution
        .meshes
        .iter()
        .zip(&solution.aero.surfaces)
        .enumerate()
    {
        let offset = grid.points.len();
        grid.points
            .extend(mesh.nodes.iter().map(|v| [v.x, v.y, v.z]));
        match bases.and_then(|b| b.get(k)) {
            Some(base) if base.nodes.len() == mesh.nodes.len() => {
                for (v, v0) in mesh.nodes.iter().zip(&base.nodes) {
                    displacement.extend_from_slice((v - v0).as_slice());
                }
            }
            _ => displacement.extend(std::iter::repeat_n(0.0, 3 * mesh.nodes.len())),
        }
        for (p, nodes) in mesh.panels.iter().enumerate() {
            let m = mesh.corner_count(p);
            let ids: Vec<usize> = if m == 3 && nodes[3] == nodes[0] {
                nodes[..3].to_vec()
            } else {
                nodes[..m].to_vec()
            };
            grid.cells.push(ids.iter().map(|n| n + offset).collect());
            cp.push(aero.cp[p]);
            mu.push(aero.mu[p]);
            sigma.push(aero.sigma[p]);
            normal.extend_from_slice(aero.normal[p].as_slice());
            area.push(aero.area[p]);
            surface.push(k as f64);
        }
    }
    grid.point_data.push(DataArray {
        name: "displacement".into(),
        components: 3,
        values: displacement,
    });
    for (name, components, values) in [
        ("Cp", 1, cp),
        ("mu", 1, mu),
        ("sigma", 1, sigma),
        ("normal", 3, normal),
        ("area", 1, area),
        ("surface", 1, surface),
    ] {
        grid.cell_data.push(DataArray {
            name: name.into(),
            components,
            values,
        });
    }
    grid
}

/// The beams at their deformed positions as line cells, point data `displacement` [m] and
/// `rotation` [rad], cell data `von_mises` [Pa] (only when every structure is a tube),
/// `failure` (largest over the element's two ends: σ_vm/σ_allow − 1 of a tube, first-ply
/// Tsai–Wu index − 1 of a composite box) and `surface`.
pub fn structure_grid(vehicle: &Vehicle, result: &StaticResult) -> UnstructuredGrid {
    let mut grid = UnstructuredGrid {
        points: Vec::new(),
        cells: Vec::new(),
        cell_type: VTK_LINE,
        point_data: Vec::new(),
        cell_data: Vec::new(),
    };
    let (mut translation, mut rotation, mut von_mises, mut failure, mut surface) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (st, u) in vehicle
        .structures
        .iter()
        .zip(result.solution.displacements())
    {
        let offset = grid.points.len();
        for ((p, t), r) in st.beam.nodes.iter().zip(&u.translation).zip(&u.rotation) {
            let x = p + t;
            grid.points.push([x.x, x.y, x.z]);
            translation.extend_from_slice(t.as_slice());
            rotation.extend_from_slice(r.as_slice());
        }
        // Tubes: von Mises stress and its failure value; composite boxes: the first-ply
        // failure value only (no von Mises stress; see below).
        let stresses = st.tube().map(|tube| element_stresses(tube, u));
        let values = match (&st.sections, &stresses) {
            (StructureSections::Tube(tube), Some(stresses)) => Some(failure_values(tube, stresses)),
            (StructureSections::CompositeBox { boxes, strengths }, _) => {
                box_element_failure(&st.beam, boxes, strengths, u)
                    .ok()
                    .map(|ends| ends.iter().flat_map(|e| e.map(|i| i - 1.0)).collect())
            }
            _ => None,
        };
        for (e, element) in st.beam.elements.iter().enumerate() {
            grid.cells
                .push(element.nodes.iter().map(|n| n + offset).collect());
            if let Some(stresses) = &stresses {
                von_mises.push(stresses[e].von_mises[0].max(stresses[e].von_mises[1]));
            }
            if let Some(values) = &values {
                let worst = values[2 * e].max(values[2 * e + 1]);
                // An element with only unrated walls has no failure value.
                failure.push(if worst.is_finite() { worst } else { f64::NAN });
            }
            surface.push(st.surface as f64);
        }
    }
    grid.point_data = vec![
        DataArray {
            name: "displacement".into(),
            components: 3,
            values: translation,
        },
        DataArray {
            name: "rotation".into(),
            components: 3,
            values: rotation,
        },
    ];
    // Each array is written only when every cell has a value: von Mises when all structures
    // are tubes, failure when every element is rated.
    let mut cell_data = Vec::new();
    if von_mises.len() == surface.len() {
        cell_data.push(DataArray {
            name: "von_mises".into(),
            components: 1,
            values: von_mises,
        });
    }
    if failure.len() == surface.len() && failure.iter().all(|f| f.is_finite()) {
        cell_data.push(DataArray {
            name: "failure".into(),
            components: 1,
            values: failure,
        });
    }
    cell_data.push(DataArray {
        name: "surface".into(),
        components: 1,
        values: surface,
    });
    grid.cell_data = cell_data;
    grid
}
