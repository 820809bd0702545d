//! The GSD file layout (version 2.0, HOOMD schema 1.4), as `gsd/gsd.c` reads it: what
//! `writers::GsdWriter` writes and what the checkpoint digests of a `.gsd` file.
//!
//! Layout of `frames.gsd` as cheerios writes it: the 256-byte header; the name list right
//! after it (NUL-terminated names, packed, padded with NULs to a multiple of 64 bytes, written
//! once); then the chunks of each frame, appended; then the index (32-byte entries sorted by
//! frame then name id, as gsd's binary search needs), rewritten after the data at every
//! frame, with the header's `index_location` pointing at it. Every byte from the name list to
//! `index_location` is written once and never changed, so the checkpoint records that range:
//! its length is `index_location` and its digest skips the header (`checkpointed_range`).

use std::io::Read;
use std::path::Path;

/// The header's size in bytes.
pub const HEADER_BYTES: u64 = 256;
/// `GSD_MAGIC_ID`.
const MAGIC: u64 = 0x65DF_65DF_65DF_65DF;
/// `gsd_make_version(2, 0)`.
const GSD_VERSION: u32 = 2 << 16;
/// The HOOMD schema version 1.4 (`gsd.hoomd` opens 1.x).
const SCHEMA_VERSION: u32 = (1 << 16) | 4;
/// One index entry's size in bytes.
pub const ENTRY_BYTES: u64 = 32;
/// The name list is allocated in blocks of this many bytes (`GSD_NAME_SIZE`).
const NAME_BLOCK: usize = 64;

/// A chunk's element type (`enum gsd_type`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum GsdType {
    /// `uint8_t`.
    U8 = 1,
    /// `uint32_t`.
    U32 = 3,
    /// `uint64_t`.
    U64 = 4,
    /// `int8_t`.
    I8 = 5,
    /// `float`.
    F32 = 9,
    /// `double`.
    F64 = 10,
}

impl GsdType {
    /// Bytes per element.
    pub fn size(self) -> u64 {
        match self {
            GsdType::U8 | GsdType::I8 => 1,
            GsdType::U32 | GsdType::F32 => 4,
            GsdType::U64 | GsdType::F64 => 8,
        }
    }
}

/// One index entry: where a chunk of one frame is and its shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Entry {
    /// The frame.
    pub frame: u64,
    /// Rows.
    pub n: u64,
    /// Offset of the chunk's data in the file.
    pub location: u64,
    /// Columns.
    pub m: u32,
    /// The name's position in the name list.
    pub id: u16,
    /// The element type.
    pub kind: GsdType,
}

impl Entry {
    /// The chunk's data size in bytes.
    pub fn bytes(&self) -> u64 {
        self.n * u64::from(self.m) * self.kind.size()
    }

    /// The entry as stored ('QQqIHBB', little-endian; flags 0).
    pub fn encode(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.frame.to_le_bytes());
        out.extend_from_slice(&self.n.to_le_bytes());
        out.extend_from_slice(&(self.location as i64).to_le_bytes());
        out.extend_from_slice(&self.m.to_le_bytes());
        out.extend_from_slice(&self.id.to_le_bytes());
        out.push(self.kind as u8);
        out.push(0);
    }
}

/// The index block of `entries`: at least one entry's room (gsd reads the first entry; a
/// zero location marks the end of the used entries), so the allocated count is never 0.
pub fn index_block(entries: &[Entry]) -> Vec<u8> {
    let mut out = Vec::with_capacity(entries.len().max(1) * ENTRY_BYTES as usize);
    for e in entries {
        e.encode(&mut out);
    }
    if entries.is_empty() {
        out.resize(ENTRY_BYTES as usize, 0);
    }
    out
}

/// The name list block: each name NUL-terminated, packed (GSD 2.0), padded with NULs to a
/// multiple of 64 bytes with at least one NUL after the last name (the empty name that ends
/// the list; gsd also requires the block's last byte to be 0).
pub fn namelist_block(names: &[&str]) -> Vec<u8> {
    let mut out = Vec::new();
    for n in names {
        out.extend_from_slice(n.as_bytes());
        out.push(0);
    }
    out.push(0);
    out.resize(out.len().div_ceil(NAME_BLOCK) * NAME_BLOCK, 0);
    out
}

/// The header of a file whose name list of `namelist_bytes` is right after the header and
/// whose index of `index_entries` (allocated) is at `index_location`.
pub fn header(application: &str, index_location: u64, index_entries: u64, namelist_bytes: u64) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER_BYTES as usize);
    for v in [MAGIC, index_location, index_entries, HEADER_BYTES, namelist_bytes / NAME_BLOCK as u64] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&SCHEMA_VERSION.to_le_bytes());
    out.extend_from_slice(&GSD_VERSION.to_le_bytes());
    for (text, len) in [(application, 64), ("hoomd", 64), ("", 80)] {
        let mut field = text.as_bytes()[..text.len().min(len - 1)].to_vec();
        field.resize(len, 0);
        out.extend_from_slice(&field);
    }
    out
}

/// Whether a run folder's output file is a GSD file (its checkpointed part is a range).
pub fn is_gsd(name: &str) -> bool {
    name.ends_with(".gsd")
}

/// The part of the GSD file at `path` a checkpoint records: from the end of the header to
/// the index (`index_location`), the bytes never rewritten. `Err` when the file is not a GSD
/// file or its index lies outside it.
pub fn checkpointed_range(path: &Path) -> std::io::Result<(u64, u64)> {
    let bad = |m: &str| std::io::Error::new(std::io::ErrorKind::InvalidData, m.to_string());
    let mut head = [0u8; 16];
    let mut file = crate::io::read::open_regular(path, crate::io::read::OUTPUT_CAP)?;
    let len = file.metadata()?.len();
    file.read_exact(&mut head)?;
    let word = |i: usize| u64::from_le_bytes(head[8 * i..8 * i + 8].try_into().expect("8 bytes"));
    if word(0) != MAGIC {
        return Err(bad("not a GSD file (no GSD magic number in its header)"));
    }
    let index = word(1);
    if !(HEADER_BYTES..=len).contains(&index) {
        return Err(bad("its header's index location lies outside the file"));
    }
    Ok((HEADER_BYTES, index))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_and_entries_have_gsd_sizes_and_fields() {
        let h = header("cheerios", 1000, 3, 128);
        assert_eq!(h.len(), HEADER_BYTES as usize);
        assert_eq!(u64::from_le_bytes(h[0..8].try_into().unwrap()), MAGIC);
        assert_eq!(u64::from_le_bytes(h[32..40].try_into().unwrap()), 2, "namelist entries of 64 bytes");
        assert_eq!(&h[48..56], b"cheerios");
        assert_eq!(&h[112..117], b"hoomd");
        let e = Entry { frame: 7, n: 5, location: 300, m: 3, id: 2, kind: GsdType::F32 };
        let mut b = Vec::new();
        e.encode(&mut b);
        assert_eq!(b.len(), ENTRY_BYTES as usize);
        assert_eq!((b[28], b[30], b[31]), (2, 9, 0), "id (u16), type, flags");
        assert_eq!(e.bytes(), 60);
        assert_eq!(index_block(&[]).len(), ENTRY_BYTES as usize, "an empty index still has one entry's room");
    }

    #[test]
    fn names_are_packed_and_end_with_an_empty_name() {
        let b = namelist_block(&["a/b", "cd"]);
        assert_eq!(b.len(), 64);
        assert_eq!(&b[..8], b"a/b\0cd\0\0");
        assert_eq!(namelist_block(&["x".repeat(63).as_str()]).len(), 128, "room for the closing NUL");
    }
}
