//! The formats of other codes that a state is written in and a packing read
//! from: one [`Format`] for both directions.

use anyhow::{Result, bail};
use std::path::Path;
use std::str::FromStr;

/// Another code's format: what `noncoax export` writes a stored state in
/// and `noncoax import` reads a packing from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Format {
    /// Plain CSV ([`crate::csv`]): a header line (`x,y,radius` and
    /// optionally `vx,vy,omega,angle`; `id` and `mass` are read and
    /// ignored) and the cell in the comment lines `# cell vector a: ax ay`
    /// and `# cell vector b: bx by`.
    Csv,
    /// A LAMMPS data file ([`crate::lammps`]), `atom_style sphere`, 2D,
    /// orthogonal or triclinic, with an optional `Velocities` section.
    Lammps,
    /// YADE ([`crate::yade`]): written, the state with its contacts and
    /// probe plan as JSON for the script `tools/yade/noncoax_probe.py`;
    /// read, the text of the YADE snippet of `docs/import.md` (a line
    /// `cell hxx hxy hyx hyy`, then `x y r` and optionally `vx vy wz` per
    /// sphere).
    Yade,
    /// VTK for ParaView ([`crate::vtk`]), written only: the three `.vtu`
    /// files of a state (particles, contacts, cell) into the folder `--out`
    /// names.
    Vtk,
}

impl FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Format, String> {
        match s {
            "csv" => Ok(Format::Csv),
            "lammps" => Ok(Format::Lammps),
            "yade" => Ok(Format::Yade),
            "vtk" => Ok(Format::Vtk),
            other => Err(format!(
                "unknown format `{other}`: use csv, lammps, yade or vtk"
            )),
        }
    }
}

impl Format {
    /// The file extension used for a default output path.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Lammps => "data",
            Format::Yade => "yade.json",
            Format::Vtk => "vtk",
        }
    }

    /// The format of a file from its extension: `.csv`, `.data` or `.lmp`
    /// (LAMMPS), `.txt` (the YADE snippet's text).
    pub fn of_path(path: &Path) -> Result<Format> {
        match path.extension().and_then(|e| e.to_str()) {
            Some("csv") => Ok(Format::Csv),
            Some("data" | "lmp") => Ok(Format::Lammps),
            Some("txt") => Ok(Format::Yade),
            _ => bail!(
                "{}: the format cannot be told from the extension (.csv, .data or .lmp, .txt): give --format csv|lammps|yade",
                path.display()
            ),
        }
    }
}
