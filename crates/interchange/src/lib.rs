//! # interchange
//!
//! Other codes' formats, in and out: a stored state written for another
//! DEM code as CSV, a LAMMPS data file or a YADE state with its contacts
//! and probe plan ([`export`], [`export::yade`]); another code's packing
//! read from the same CSV and LAMMPS formats or a YADE snippet, checked and
//! stored as the packing of a run ([`import`]); another code's probe table
//! read as a run folder that the fit and the report take as ours
//! ([`probe_table`]); and the stored states as VTK files for ParaView
//! ([`vtk`]).

pub mod export;
pub mod import;
pub mod probe_table;
pub mod vtk;
