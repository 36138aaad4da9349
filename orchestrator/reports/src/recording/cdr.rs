//! Little-endian CDR (XCDR1), as Foxglove reads it with an OMG IDL
//! schema: the encoding of `/state` and `/velocity`.

/// CDR_LE's encapsulation header; alignment counts from after it.
pub(super) const HEADER: [u8; 4] = [0, 1, 0, 0];

/// A message being encoded, its header written.
pub(super) struct Writer(pub Vec<u8>);

impl Writer {
    pub fn with_capacity(bytes: usize) -> Self {
        let mut out = Vec::with_capacity(bytes + HEADER.len());
        out.extend_from_slice(&HEADER);
        Self(out)
    }
    fn align(&mut self, n: usize) {
        while !(self.0.len() - HEADER.len()).is_multiple_of(n) {
            self.0.push(0);
        }
    }
    pub fn u32(&mut self, v: u32) {
        self.align(4);
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u64(&mut self, v: u64) {
        self.align(8);
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64(&mut self, v: f64) {
        self.align(8);
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub fn bool(&mut self, v: bool) {
        self.0.push(u8::from(v));
    }
}

/// A message being decoded; every error says where it went wrong.
pub(super) struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    /// A reader past the header, or why the bytes are not CDR_LE.
    pub fn new(bytes: &'a [u8]) -> Result<Self, String> {
        if bytes.get(..HEADER.len()) != Some(&HEADER[..]) {
            return Err("not little-endian CDR (bad encapsulation header)".into());
        }
        Ok(Self {
            bytes,
            at: HEADER.len(),
        })
    }
    fn take(&mut self, align: usize, n: usize) -> Result<&[u8], String> {
        let body = self.at - HEADER.len();
        self.at += (align - body % align) % align;
        let end = self.at + n;
        let slice = self
            .bytes
            .get(self.at..end)
            .ok_or_else(|| format!("truncated at byte {}", self.at))?;
        self.at = end;
        Ok(slice)
    }
    pub fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4, 4)?.try_into().unwrap()))
    }
    pub fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8, 8)?.try_into().unwrap()))
    }
    pub fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.take(8, 8)?.try_into().unwrap()))
    }
    pub fn bool(&mut self) -> Result<bool, String> {
        match self.take(1, 1)?[0] {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("boolean byte {b} at {}", self.at - 1)),
        }
    }
    /// A sequence's length, if `n` elements of at least `min_bytes` each
    /// can fit in what is left.
    pub fn len(&mut self, min_bytes: usize) -> Result<usize, String> {
        let n = self.u32()? as usize;
        if n > (self.bytes.len() - self.at) / min_bytes.max(1) {
            return Err(format!(
                "{n} elements cannot fit in {} bytes",
                self.bytes.len()
            ));
        }
        Ok(n)
    }
    /// Every byte was read.
    pub fn end(self) -> Result<(), String> {
        match self.bytes.len() - self.at {
            0 => Ok(()),
            left => Err(format!("{left} bytes left over")),
        }
    }
}
