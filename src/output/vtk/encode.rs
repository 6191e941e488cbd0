//! The VTK XML encoding (UnstructuredGrid, inline binary, little-endian, UInt64 headers).
//!
//! Written directly rather than through vtkio's writer: vtkio 0.7.0-rc2 converts and escapes
//! element by element (about 7 ms for a 200-station frame, 30-40 ms with zlib, where 1 ms is
//! the budget), writes no dataset-level FieldData, and adds an empty extra block to the zlib
//! header of arrays whose size is a multiple of the 32 KiB block. vtkio stays the independent
//! reader of the round-trip tests.

use super::{Compression, VtkError};

/// Raw little-endian array bytes after an 8-byte slot for the uncompressed size header.
pub(super) struct Raw {
    bytes: Vec<u8>,
}

impl Raw {
    pub(super) fn with_capacity(n: usize) -> Self {
        let mut bytes = Vec::with_capacity(8 + n);
        bytes.extend_from_slice(&[0; 8]);
        Raw { bytes }
    }
    pub(super) fn f64(&mut self, v: f64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub(super) fn f64s<const N: usize>(&mut self, v: &[f64; N]) {
        for x in v {
            self.f64(*x);
        }
    }
    pub(super) fn i64(&mut self, v: i64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub(super) fn u8(&mut self, v: u8) {
        self.bytes.push(v);
    }
    fn data_len(&self) -> usize {
        self.bytes.len() - 8
    }
}

#[derive(Clone, Copy)]
pub(super) enum Kind {
    F64,
    I64,
    U8,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::F64 => "Float64",
            Kind::I64 => "Int64",
            Kind::U8 => "UInt8",
        }
    }
}

/// Uncompressed size of a zlib block, as VTK writes it.
const BLOCK: usize = 32768;

pub(super) struct VtuWriter {
    out: Vec<u8>,
    compression: Compression,
    zbuf: Vec<u8>,
    zheader: Vec<u8>,
}

impl VtuWriter {
    pub(super) fn new(compression: Compression, capacity: usize) -> Self {
        VtuWriter { out: Vec::with_capacity(capacity), compression, zbuf: Vec::new(), zheader: Vec::new() }
    }

    fn text(&mut self, s: &str) {
        self.out.extend_from_slice(s.as_bytes());
    }

    pub(super) fn begin(&mut self, field: Option<&[(&str, &[f64])]>, n_points: usize, n_cells: usize) {
        let compressor = match self.compression {
            Compression::None => "",
            Compression::Zlib { .. } => " compressor=\"vtkZLibDataCompressor\"",
        };
        self.text(&format!(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" \
             byte_order=\"LittleEndian\" header_type=\"UInt64\"{compressor}>\n  <UnstructuredGrid>\n"
        ));
        if let Some(arrays) = field {
            // Field data in ASCII with round-trip-exact numbers (a few values).
            self.text("    <FieldData>\n");
            for (name, values) in arrays {
                let comps =
                    if values.len() > 1 { format!(" NumberOfComponents=\"{}\"", values.len()) } else { String::new() };
                let text: Vec<String> = values.iter().map(|v| fmt_f64(*v)).collect();
                self.text(&format!(
                    "      <DataArray type=\"Float64\" Name=\"{name}\"{comps} NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>\n",
                    text.join(" ")
                ));
            }
            self.text("    </FieldData>\n");
        }
        self.text(&format!("    <Piece NumberOfPoints=\"{n_points}\" NumberOfCells=\"{n_cells}\">\n"));
    }

    pub(super) fn open(&mut self, tag: &str, attrs: &str) {
        self.text(&format!("      <{tag}{attrs}>\n"));
    }

    pub(super) fn close(&mut self, tag: &str) {
        self.text(&format!("      </{tag}>\n"));
    }

    pub(super) fn array(&mut self, name: &str, kind: Kind, components: usize, raw: &mut Raw) -> Result<(), VtkError> {
        let comps = if components > 1 { format!(" NumberOfComponents=\"{components}\"") } else { String::new() };
        self.text(&format!(
            "        <DataArray type=\"{}\" Name=\"{name}\"{comps} format=\"binary\">\n          ",
            kind.name()
        ));
        let n = raw.data_len();
        match self.compression {
            Compression::None => {
                raw.bytes[..8].copy_from_slice(&(n as u64).to_le_bytes());
                base64_append(&mut self.out, &raw.bytes);
            }
            Compression::Zlib { level } => {
                // [nb][nu][np][nc_1 … nc_nb] then the blocks, base64-encoded separately.
                let data = &raw.bytes[8..];
                let nb = n.div_ceil(BLOCK);
                self.zbuf.clear();
                self.zheader.clear();
                for v in [nb, BLOCK, n % BLOCK] {
                    self.zheader.extend_from_slice(&(v as u64).to_le_bytes());
                }
                let mut z = flate2::Compress::new(flate2::Compression::new(level), true);
                for block in data.chunks(BLOCK) {
                    z.reset();
                    let before = self.zbuf.len();
                    loop {
                        self.zbuf.reserve(block.len() / 2 + 1024);
                        let done = z.total_in() as usize;
                        let status = z
                            .compress_vec(&block[done..], &mut self.zbuf, flate2::FlushCompress::Finish)
                            .map_err(|e| VtkError::Encode(format!("zlib: {e}")))?;
                        if status == flate2::Status::StreamEnd {
                            break;
                        }
                    }
                    self.zheader.extend_from_slice(&((self.zbuf.len() - before) as u64).to_le_bytes());
                }
                base64_append(&mut self.out, &self.zheader);
                base64_append(&mut self.out, &self.zbuf);
            }
        }
        self.text("\n        </DataArray>\n");
        Ok(())
    }

    pub(super) fn geometry(
        &mut self,
        points: &mut Raw,
        conn: &mut Raw,
        offsets: &mut Raw,
        n_cells: usize,
    ) -> Result<(), VtkError> {
        self.open("Points", "");
        self.array("Points", Kind::F64, 3, points)?;
        self.close("Points");
        self.open("Cells", "");
        self.array("connectivity", Kind::I64, 1, conn)?;
        self.array("offsets", Kind::I64, 1, offsets)?;
        let mut types = Raw::with_capacity(n_cells);
        types.bytes.resize(8 + n_cells, VTK_HEXAHEDRON);
        self.array("types", Kind::U8, 1, &mut types)?;
        self.close("Cells");
        Ok(())
    }

    pub(super) fn end(mut self) -> Vec<u8> {
        self.text("    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
        self.out
    }
}

/// VTK's cell type code of a hexahedron.
const VTK_HEXAHEDRON: u8 = 12;

fn base64_append(out: &mut Vec<u8>, bytes: &[u8]) {
    use base64::Engine as _;
    let start = out.len();
    let len = base64::encoded_len(bytes.len(), true).expect("array size fits in memory");
    out.resize(start + len, 0);
    let written =
        base64::engine::general_purpose::STANDARD.encode_slice(bytes, &mut out[start..]).expect("output sized above");
    debug_assert_eq!(written, len);
}

/// A round-trip-exact decimal for XML text (shortest digits that read back to the same f64).
pub(super) fn fmt_f64(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}
