// The marker labels of a C3D file, read in the browser so that they can be offered in lists
// before anything is sent: just the header's first two words and the POINT group's LABELS,
// LABELS2, … and UNITS of the parameter section (the C3D specification, c3d.org, "The C3D
// file format", chapters 2–3). The service reads the whole file again itself.
//
// Layout read here:
//   header (first 512-byte block): byte 0, the number (from 1) of the parameter section's
//     first block; byte 1, 0x50, the key of every C3D file; bytes 2–3, the points stored per
//     frame (a 16-bit word in the processor's byte order).
//   parameter section: 4 bytes (byte 2 the number of 512-byte blocks, byte 3 the processor:
//     84 Intel, 85 DEC, both little-endian, 86 MIPS, big-endian), then one record after
//     another:
//       int8 name length (negative when locked), int8 group id (negative: the group itself;
//       positive: a parameter of that group), the name, a 16-bit offset from the offset's own
//       first byte to the next record (0 after the last);
//       a parameter goes on: int8 type (−1 character, 1 byte, 2 int16, 4 float), uint8 number
//       of dimensions, that many uint8 dimensions, the data (column-major; for characters
//       the first dimension is the length of each string).

const BLOCK = 512;
const KEY = 0x50;

/** Whether `head` (at least the file's first two bytes) is a C3D file's, as the service tells. */
export function isC3d(head) {
  return head.length >= 2 && head[1] === KEY;
}

/**
 * The labels of `file` (a Blob): `{points, labels, units}` where `labels` are those of the
 * stored points (the first `points` of LABELS, LABELS2, …, padding removed) and `units` the
 * POINT:UNITS text, or null when the file has none. Throws an Error saying what is wrong.
 */
export async function readC3dLabels(file) {
  const header = new Uint8Array(await file.slice(0, BLOCK).arrayBuffer());
  if (header.length < 4 || !isC3d(header)) throw new Error("it does not start as a C3D file does");
  const start = (header[0] - 1) * BLOCK;
  if (header[0] < 1) throw new Error("its header points to no parameter section");
  const top = new Uint8Array(await file.slice(start, start + 4).arrayBuffer());
  if (top.length < 4) throw new Error("it ends before its parameter section");
  const little = top[3] !== 86;
  if (top[3] < 84 || top[3] > 86) throw new Error(`its processor type ${top[3]} is not 84, 85 or 86`);
  const bytes = new Uint8Array(await file.slice(start, start + top[2] * BLOCK).arrayBuffer());
  const view = new DataView(bytes.buffer);
  const points = new DataView(header.buffer).getUint16(2, little);
  const params = readParameters(bytes, view, little);
  const groupId = [...params.groups].find(([, name]) => name === "POINT")?.[0];
  const point = (name) => params.list.find((p) => p.group === groupId && p.name === name);
  const labels = [];
  for (let n = 1; ; n += 1) {
    const found = point(n === 1 ? "LABELS" : `LABELS${n}`);
    if (!found) break;
    labels.push(...strings(found, bytes));
  }
  if (labels.length === 0) throw new Error("its parameter section has no POINT:LABELS");
  const units = point("UNITS");
  return { points, labels: labels.slice(0, points), units: units ? strings(units, bytes)[0] || null : null };
}

/** Every record of the parameter section: the groups' names by id, and the parameters. */
function readParameters(bytes, view, little) {
  const groups = new Map();
  const list = [];
  let at = 4;
  while (at + 4 <= bytes.length) {
    const length = Math.abs(view.getInt8(at));
    const id = view.getInt8(at + 1);
    if (length === 0) break;
    const name = text(bytes, at + 2, length).toUpperCase();
    const offsetAt = at + 2 + length;
    if (offsetAt + 2 > bytes.length) throw new Error("its parameter section is cut short");
    const next = view.getUint16(offsetAt, little);
    if (id < 0) {
      groups.set(-id, name);
    } else {
      list.push({ group: id, name, at: offsetAt + 2 });
    }
    if (next === 0) break;
    at = offsetAt + next;
  }
  return { groups, list };
}

/** A character parameter's strings, trailing spaces and NULs removed. */
function strings(param, bytes) {
  let at = param.at;
  const type = bytes[at];
  const dims = [...bytes.subarray(at + 2, at + 2 + bytes[at + 1])];
  if (type !== 0xff) throw new Error(`POINT:${param.name} is not text`);
  at += 2 + dims.length;
  const length = dims[0] ?? 1;
  const count = dims.slice(1).reduce((a, b) => a * b, 1);
  if (at + length * count > bytes.length) throw new Error(`POINT:${param.name} is cut short`);
  return Array.from({ length: count }, (_, i) => text(bytes, at + i * length, length).replace(/[\s\0]+$/, ""));
}

function text(bytes, at, length) {
  return String.fromCharCode(...bytes.subarray(at, at + length));
}
