//! # interchange
//!
//! Other codes' formats, in and out: a stored state written for another
//! DEM code as CSV, a LAMMPS data file or a YADE state with its contacts
//! and probe plan ([`export`]); another code's packing read from the same
//! CSV and LAMMPS formats or a YADE snippet, checked and stored as the
//! packing of a run ([`import`]); one module per format with its writer and
//! its reader ([`csv`], [`lammps`], [`yade`]), one [`Format`] naming them;
//! another code's probe table read as a run folder that the fit and the report take as ours
//! ([`probe_table`]); and the stored states as VTK files for ParaView
//! ([`vtk`]).

pub mod csv;
pub mod export;
pub mod format;
pub mod import;
pub mod lammps;
pub mod lammps3d;
pub mod probe_table;
pub mod vtk;
pub mod yade;
pub mod yade3d;

pub use format::Format;
