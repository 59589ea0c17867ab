//! ParaView output: a small VTK XML writer (ASCII `UnstructuredGrid`, `.vtu`) and `.pvd`
//! collections (Kitware, "VTK File Formats", VTK User's Guide 11th ed., 2010, §19.3 "XML File
//! Formats"; the `.pvd` collection of ParaView). The grids of a study's results are built by
//! the study (e.g. the static study's aero and structure grids).
//!
//! Floats are written in Rust's shortest round-trip form, so a reader recovers every value
//! exactly.

use std::fmt::Write as _;

/// VTK cell type of a 2-node line.
pub const VTK_LINE: u8 = 3;
/// VTK cell type of a 4-node quadrilateral.
pub const VTK_QUAD: u8 = 9;
/// VTK cell type of a 3-node triangle (written for 3-node cells of a [`VTK_QUAD`] grid).
pub const VTK_TRIANGLE: u8 = 5;

/// A named data array: `components` values per point or cell, interleaved.
#[derive(Debug, Clone, PartialEq)]
pub struct DataArray {
    /// Array name as ParaView shows it.
    pub name: String,
    /// Values per tuple (1 scalar, 3 vector).
    pub components: usize,
    /// The values, tuple after tuple.
    pub values: Vec<f64>,
}

/// An unstructured grid of cells of one VTK type.
#[derive(Debug, Clone, PartialEq)]
pub struct UnstructuredGrid {
    /// Point coordinates [m].
    pub points: Vec<[f64; 3]>,
    /// Each cell's point indices.
    pub cells: Vec<Vec<usize>>,
    /// VTK cell type of every cell ([`VTK_QUAD`], [`VTK_LINE`]).
    pub cell_type: u8,
    /// Arrays with one tuple per point.
    pub point_data: Vec<DataArray>,
    /// Arrays with one tuple per cell.
    pub cell_data: Vec<DataArray>,
}

fn write_array(out: &mut String, a: &DataArray) {
    let _ = writeln!(
        out,
        "        <DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{}\" \
         format=\"ascii\">",
        a.name, a.components
    );
    for tuple in a.values.chunks(a.components.max(1)) {
        out.push_str("          ");
        for (k, v) in tuple.iter().enumerate() {
            if k > 0 {
                out.push(' ');
            }
            // Non-finite values are written as `nan`, which VTK (strtod) and numpy read.
            if v.is_finite() {
                let _ = write!(out, "{v:e}");
            } else {
                out.push_str("nan");
            }
        }
        out.push('\n');
    }
    out.push_str("        </DataArray>\n");
}

impl UnstructuredGrid {
    /// The grid as a VTK XML `UnstructuredGrid` file (ASCII).
    pub fn to_vtu(&self) -> String {
        let mut out = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" \
             byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n",
        );
        let _ = writeln!(
            out,
            "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
            self.points.len(),
            self.cells.len()
        );
        out.push_str("      <PointData>\n");
        for a in &self.point_data {
            write_array(&mut out, a);
        }
        out.push_str("      </PointData>\n      <CellData>\n");
        for a in &self.cell_data {
            write_array(&mut out, a);
        }
        out.push_str("      </CellData>\n      <Points>\n");
        write_array(
            &mut out,
            &DataArray {
                name: "Points".into(),
                components: 3,
                values: self.points.iter().flatten().copied().collect(),
            },
        );
        out.push_str("      </Points>\n      <Cells>\n");
        out.push_str("        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
        for c in &self.cells {
            let ids: Vec<String> = c.iter().map(usize::to_string).collect();
            let _ = writeln!(out, "          {}", ids.join(" "));
        }
        out.push_str("        </DataArray>\n");
        out.push_str("        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
        let mut offset = 0;
        for c in &self.cells {
            offset += c.len();
            let _ = writeln!(out, "          {offset}");
        }
        out.push_str("        </DataArray>\n");
        out.push_str("        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
        for c in &self.cells {
            let t = if self.cell_type == VTK_QUAD && c.len() == 3 {
                VTK_TRIANGLE
            } else {
                self.cell_type
            };
            let _ = writeln!(out, "          {t}");
        }
        out.push_str(
            "        </DataArray>\n      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n\
             </VTKFile>\n",
        );
        out
    }
}

/// One data set of a `.pvd` collection.
#[derive(Debug, Clone, PartialEq)]
pub struct PvdEntry {
    /// The time step (a sweep point's index, a simulation's time [s]).
    pub timestep: f64,
    /// Part number (several files per step, e.g. aero 0 and structure 1).
    pub part: usize,
    /// File name relative to the `.pvd`.
    pub file: String,
}

/// A ParaView data collection (`.pvd`) of `entries`.
pub fn pvd_collection(entries: &[PvdEntry]) -> String {
    let mut out = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" \
         byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for e in entries {
        let _ = writeln!(
            out,
            "    <DataSet timestep=\"{:e}\" group=\"\" part=\"{}\" file=\"{}\"/>",
            e.timestep,
            e.part,
            crate::markup::escape(&e.file)
        );
    }
    out.push_str("  </Collection>\n</VTKFile>\n");
    out
}
