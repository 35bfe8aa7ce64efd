//! Reading a glTF file and resolving its buffers without the `gltf` crate's `import` feature.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

use super::{base64, io_error};

/// A parsed glTF document with the bytes of every buffer.
#[derive(Clone, Debug)]
pub struct GltfSource {
    /// The validated glTF document.
    pub document: gltf::Document,
    /// The bytes of each buffer, indexed like `document.buffers()`.
    pub buffers: Vec<Vec<u8>>,
    /// The file the document came from, if any (names it in messages).
    pub path: Option<PathBuf>,
}

impl GltfSource {
    /// Reads a `.glb` or `.gltf` file; external buffers are looked up next to it.
    pub fn open(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path)
            .map_err(|e| io_error(format!("cannot read {}: {e}", path.display())))?;
        let mut source = Self::from_slice(&bytes, path.parent())
            .map_err(|e| Error::new(e.kind, format!("{}: {}", path.display(), e.message)))?;
        source.path = Some(path.to_path_buf());
        Ok(source)
    }

    /// Parses glTF (JSON or GLB) from memory. `base_dir` is where relative buffer URIs are
    /// resolved; without it a file reference is an error.
    pub fn from_slice(bytes: &[u8], base_dir: Option<&Path>) -> Result<Self> {
        let gltf = gltf::Gltf::from_slice(bytes)
            .map_err(|e| io_error(format!("not a valid glTF 2.0 file: {e}")))?;
        let mut blob = gltf.blob;
        let buffers = gltf
            .document
            .buffers()
            .map(|buffer| load_buffer(&buffer, &mut blob, base_dir))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            document: gltf.document,
            buffers,
            path: None,
        })
    }

    /// The bytes of buffer `index` (for the `gltf` crate's readers).
    pub fn buffer_data(&self, buffer: gltf::Buffer<'_>) -> Option<&[u8]> {
        self.buffers.get(buffer.index()).map(Vec::as_slice)
    }
}

/// The bytes of one buffer, checked to be at least as long as it claims.
fn load_buffer(
    buffer: &gltf::Buffer<'_>,
    blob: &mut Option<Vec<u8>>,
    base_dir: Option<&Path>,
) -> Result<Vec<u8>> {
    let data = match buffer.source() {
        gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
            io_error(format!(
                "buffer {} refers to the GLB binary chunk, which is missing",
                buffer.index()
            ))
        })?,
        gltf::buffer::Source::Uri(uri) => load_uri(uri, base_dir)?,
    };
    if data.len() < buffer.length() {
        return Err(io_error(format!(
            "buffer {} has {} bytes but declares byteLength {}",
            buffer.index(),
            data.len(),
            buffer.length()
        )));
    }
    Ok(data)
}

/// The bytes behind a buffer URI: a base64 `data:` URI or a relative file path.
fn load_uri(uri: &str, base_dir: Option<&Path>) -> Result<Vec<u8>> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (header, payload) = rest
            .split_once(',')
            .ok_or_else(|| io_error("malformed data: URI (no ',')"))?;
        if !header.ends_with(";base64") {
            return Err(io_error(format!(
                "unsupported data: URI encoding {header:?} (only base64 is supported)"
            )));
        }
        return base64::decode(payload);
    }
    if uri.contains("://") {
        return Err(io_error(format!(
            "unsupported buffer URI {uri:?}: only relative files and data: URIs are read"
        )));
    }
    let dir = base_dir.ok_or_else(|| {
        io_error(format!(
            "buffer URI {uri:?} refers to a file, but the glTF was not read from a file"
        ))
    })?;
    let path = dir.join(percent_decode(uri));
    std::fs::read(&path)
        .map_err(|e| io_error(format!("cannot read buffer file {}: {e}", path.display())))
}

/// Decodes `%XX` escapes of a URI path (glTF URIs are RFC 3986); invalid escapes stay as they are.
fn percent_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let escape = (bytes[i] == b'%')
            .then(|| uri.get(i + 1..i + 3))
            .flatten()
            .and_then(|hex| u8::from_str_radix(hex, 16).ok());
        match escape {
            Some(byte) => {
                out.push(byte);
                i += 3;
            }
            None => {
                out.push(bytes[i]);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::{load_uri, percent_decode};

    #[test]
    fn percent_decoding_keeps_invalid_escapes() {
        assert_eq!(percent_decode("my%20file.bin"), "my file.bin");
        assert_eq!(percent_decode("100%.bin"), "100%.bin");
        assert_eq!(percent_decode("a%zzb"), "a%zzb");
    }

    #[test]
    fn data_uris_decode_and_others_are_refused() {
        let bytes = load_uri("data:application/octet-stream;base64,AAEC", None).unwrap();
        assert_eq!(bytes, vec![0, 1, 2]);
        let error = load_uri("data:application/octet-stream,abc", None).unwrap_err();
        assert!(error.message.contains("only base64"), "{}", error.message);
        let error = load_uri("https://example.com/a.bin", None).unwrap_err();
        assert!(
            error.message.contains("unsupported buffer URI"),
            "{}",
            error.message
        );
        let error = load_uri("a.bin", None).unwrap_err();
        assert!(
            error.message.contains("not read from a file"),
            "{}",
            error.message
        );
    }
}
