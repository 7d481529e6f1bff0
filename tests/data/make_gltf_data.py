#!/usr/bin/env python3
"""Writes the small glTF test inputs of tests/loader_gltf_test.cpp (run from tests/data/).

Each file exercises one feature or one malformation; the numbers here are the expectations
the tests check."""
import base64, json, math, struct, zlib


def png_rgb(w, h, pixels):
    """A minimal 8-bit RGB PNG (colour type 2)."""
    raw = b''.join(b'\x00' + bytes(sum((list(p) for p in pixels[y * w:(y + 1) * w]), []))
                   for y in range(h))
    def chunk(tag, data):
        return struct.pack('>I', len(data)) + tag + data + struct.pack('>I', zlib.crc32(tag + data))
    return (b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0)) +
            chunk(b'IDAT', zlib.compress(raw)) + chunk(b'IEND', b''))


class Builder:
    def __init__(self):
        self.buf = bytearray()
        self.views, self.accessors = [], []

    def view(self, data, stride=None):
        while len(self.buf) % 4:
            self.buf += b'\x00'
        v = {'buffer': 0, 'byteOffset': len(self.buf), 'byteLength': len(data)}
        if stride:
            v['byteStride'] = stride
        self.buf += data
        self.views.append(v)
        return len(self.views) - 1

    def accessor(self, view, ctype, count, type_, offset=0, normalized=False, **extra):
        a = {'bufferView': view, 'componentType': ctype, 'count': count, 'type': type_}
        if offset:
            a['byteOffset'] = offset
        if normalized:
            a['normalized'] = True
        a.update(extra)
        self.accessors.append(a)
        return len(self.accessors) - 1

    def gltf(self, uri=None, **rest):
        g = {'asset': {'version': '2.0'}, 'bufferViews': self.views, 'accessors': self.accessors,
             'buffers': [{'byteLength': len(self.buf),
                          'uri': uri or 'data:application/octet-stream;base64,' +
                          base64.b64encode(bytes(self.buf)).decode()}]}
        g.update(rest)
        return g


FLOAT, UBYTE, USHORT, UINT = 5126, 5121, 5123, 5125


def features():
    """Node hierarchy (TRS + matrix, a mirroring node), interleaved attributes with
    byteStride, ubyte / ushort / uint indices and no indices, a LINES primitive, normalized
    ushort UVs, a 3-channel PNG texture, material extensions, a camera, three lights."""
    b = Builder()
    # Quad in the XY plane, interleaved position + normal (stride 24).
    quad = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    inter = b''.join(struct.pack('<6f', *p, 0, 0, 1) for p in quad)
    vi = b.view(inter, stride=24)
    pos = b.accessor(vi, FLOAT, 4, 'VEC3', min=[0, 0, 0], max=[1, 1, 0])
    nrm = b.accessor(vi, FLOAT, 4, 'VEC3', offset=12)
    uv = b.accessor(b.view(struct.pack('<8H', 0, 0, 65535, 0, 65535, 65535, 0, 65535)),
                    USHORT, 4, 'VEC2', normalized=True)
    i8 = b.accessor(b.view(bytes([0, 1, 2, 0, 2, 3])), UBYTE, 6, 'SCALAR')
    i16 = b.accessor(b.view(struct.pack('<6H', 0, 1, 2, 0, 2, 3)), USHORT, 6, 'SCALAR')
    i32 = b.accessor(b.view(struct.pack('<6I', 0, 1, 2, 0, 2, 3)), UINT, 6, 'SCALAR')
    # A lone triangle without indices or normals (flat normals computed).
    tri = b.accessor(b.view(struct.pack('<9f', 0, 0, 0, 1, 0, 0, 0, 1, 0)), FLOAT, 3, 'VEC3',
                     min=[0, 0, 0], max=[1, 1, 0])
    img = b.view(png_rgb(2, 2, [(255, 0, 0), (0, 255, 0), (0, 0, 255), (255, 255, 255)]))
    s = math.sqrt(0.5)
    g = b.gltf(
        extensionsUsed=['KHR_lights_punctual', 'KHR_materials_emissive_strength',
                        'KHR_materials_transmission', 'KHR_materials_ior'],
        scene=0,
        scenes=[{'nodes': [0, 3]}],
        nodes=[
            {'mesh': 0, 'translation': [10, 0, 0], 'rotation': [0, 0, s, s], 'scale': [2, 2, 2],
             'children': [1, 2]},
            {'mesh': 1, 'matrix': [-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]},
            {'camera': 0, 'translation': [0, 0, 5]},
            {'children': [4, 5, 6], 'translation': [0, 100, 0]},
            {'extensions': {'KHR_lights_punctual': {'light': 0}}, 'translation': [0, 3, 0]},
            {'extensions': {'KHR_lights_punctual': {'light': 1}},
             'rotation': [-s, 0, 0, s]},  # -90 deg about X: -Z becomes -Y
            {'extensions': {'KHR_lights_punctual': {'light': 2}}},
        ],
        meshes=[
            {'name': 'quads', 'primitives': [
                {'attributes': {'POSITION': pos, 'NORMAL': nrm, 'TEXCOORD_0': uv},
                 'indices': i8, 'material': 0},
                {'attributes': {'POSITION': pos}, 'indices': i16, 'mode': 1},
                {'attributes': {'POSITION': pos}, 'indices': i32}]},
            {'name': 'mirrored', 'primitives': [
                {'attributes': {'POSITION': tri}},
                {'attributes': {'POSITION': pos}, 'indices': i16}]},
        ],
        materials=[{
            'name': 'fancy',
            'pbrMetallicRoughness': {'baseColorFactor': [0.5, 0.25, 1.0, 1.0],
                                     'metallicFactor': 0.5, 'roughnessFactor': 0.5,
                                     'baseColorTexture': {'index': 0}},
            'emissiveFactor': [1, 0.5, 0],
            'extensions': {'KHR_materials_emissive_strength': {'emissiveStrength': 2.0},
                           'KHR_materials_transmission': {'transmissionFactor': 0.8},
                           'KHR_materials_ior': {'ior': 1.3}}}],
        textures=[{'source': 0}],
        images=[{'bufferView': img, 'mimeType': 'image/png'}],
        cameras=[{'type': 'perspective',
                  'perspective': {'yfov': 0.8, 'aspectRatio': 1.5, 'znear': 0.1}}],
        extensions={'KHR_lights_punctual': {'lights': [
            {'type': 'point', 'color': [1, 0.5, 0.25], 'intensity': 4},
            {'type': 'spot', 'intensity': 2,
             'spot': {'innerConeAngle': 0.3, 'outerConeAngle': 0.6}},
            {'type': 'directional', 'intensity': 3}]}})
    return g


def single_triangle(positions, indices=None, ctype=FLOAT, pack='<9f'):
    b = Builder()
    p = b.accessor(b.view(struct.pack(pack, *positions)), ctype, len(positions) // 3, 'VEC3')
    prim = {'attributes': {'POSITION': p}}
    if indices is not None:
        prim['indices'] = b.accessor(b.view(struct.pack('<%dH' % len(indices), *indices)),
                                     USHORT, len(indices), 'SCALAR')
    return b, {'scenes': [{'nodes': [0]}], 'nodes': [{'mesh': 0}],
               'meshes': [{'primitives': [prim]}]}


def write(name, g):
    with open(name, 'w') as f:
        json.dump(g, f, indent=1)


write('gltf_features.gltf', features())

b, rest = single_triangle([0, 0, 0, 1, 0, 0, 0, 1, 0], [0, 1, 99])
write('gltf_bad_index.gltf', b.gltf(**rest))

b, rest = single_triangle([0, 0, 0, float('nan'), 0, 0, 0, 1, 0])
write('gltf_nan.gltf', b.gltf(**rest))

b, rest = single_triangle([0, 0, 0, 1, 0, 0, 0, 1, 0])
g = b.gltf(**rest)
g['accessors'][0]['count'] = 30  # 30 vertices claimed, 3 stored
write('gltf_short_view.gltf', g)

b, rest = single_triangle([0, 0, 0, 1, 0, 0, 0, 1, 0])
g = b.gltf(uri='gltf_external.bin', **rest)
write('gltf_external.gltf', g)
with open('gltf_external.bin', 'wb') as f:
    f.write(bytes(b.buf))

# The same triangle as a GLB: header, JSON chunk, BIN chunk.
b, rest = single_triangle([0, 0, 0, 2, 0, 0, 0, 2, 0])
g = b.gltf(**rest)
del g['buffers'][0]['uri']
js = json.dumps(g).encode()
js += b' ' * ((4 - len(js) % 4) % 4)
bn = bytes(b.buf) + b'\x00' * ((4 - len(b.buf) % 4) % 4)
glb = (struct.pack('<4sII', b'glTF', 2, 12 + 8 + len(js) + 8 + len(bn)) +
       struct.pack('<I4s', len(js), b'JSON') + js + struct.pack('<I4s', len(bn), b'BIN\x00') + bn)
with open('gltf_triangle.glb', 'wb') as f:
    f.write(glb)
with open('gltf_truncated.glb', 'wb') as f:
    f.write(glb[:len(glb) - 20])

# Non-uniform scale: a triangle in the plane x + y = 1 with its normal given; under scale
# (2, 1, 1) the normal must follow the inverse transpose, (0.5, 1, 0) normalised.
b = Builder()
p = b.accessor(b.view(struct.pack('<9f', 1, 0, 0, 0, 1, 0, 0, 1, 1)), FLOAT, 3, 'VEC3')
r = math.sqrt(0.5)
n = b.accessor(b.view(struct.pack('<9f', r, r, 0, r, r, 0, r, r, 0)), FLOAT, 3, 'VEC3')
write('gltf_nonuniform.gltf', b.gltf(
    scenes=[{'nodes': [0]}], nodes=[{'mesh': 0, 'scale': [2, 1, 1]}],
    meshes=[{'primitives': [{'attributes': {'POSITION': p, 'NORMAL': n}}]}]))
