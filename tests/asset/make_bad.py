#!/usr/bin/env python3
"""Bad asset files for the qbatch-anim tests, made from the real test models.

usage: make_bad.py OUTDIR [MODELS]   (MODELS: /usr/share/assimp/models by default)

Writes into OUTDIR (created if missing) one file per bad case and prints one line per file,
"NAME<TAB>what is wrong with it". Every file here must make `qbatch-anim info|sample|skin`
exit 2 with "FILE: message" on stderr. What assimp 5.2 itself makes of each (aiImportFile
with flags 0) is in the comment of each case; the cases assimp accepts are the ones the
library has to catch on its own.
"""
import base64
import json
import os
import struct
import sys

GLTF_USHORT, GLTF_UBYTE = 5123, 5121


def read(models, rel):
    with open(os.path.join(models, rel), 'rb') as f:
        return f.read()


def gltf_bad_joint(src):
    """simple_skin.gltf with one vertex's second influence on joint 7 (the skin has 2 joints),
    its weight left non-zero. The buffers are data: URIs (base64); the one JOINTS_0 reads is
    decoded, patched and re-encoded, so the JSON and every other byte stay as they were."""
    doc = json.loads(src)
    prim = doc['meshes'][0]['primitives'][0]
    acc = doc['accessors'][prim['attributes']['JOINTS_0']]
    wacc = doc['accessors'][prim['attributes']['WEIGHTS_0']]
    view = doc['bufferViews'][acc['bufferView']]
    buf = doc['buffers'][view['buffer']]
    head, b64 = buf['uri'].split(',', 1)
    data = bytearray(base64.b64decode(b64))
    size = {GLTF_USHORT: 2, GLTF_UBYTE: 1}[acc['componentType']]
    stride = view.get('byteStride', 4 * size)
    # a vertex whose slot-1 weight is non-zero, so the bad index is not hidden by a 0 weight
    wview = doc['bufferViews'][wacc['bufferView']]
    wdata = base64.b64decode(doc['buffers'][wview['buffer']]['uri'].split(',', 1)[1])
    wstride = wview.get('byteStride', 16)
    vertex = None
    for v in range(acc['count']):
        at = wview.get('byteOffset', 0) + wacc.get('byteOffset', 0) + v * wstride + 4
        if struct.unpack_from('<f', wdata, at)[0] > 0:
            vertex = v
            break
    assert vertex is not None, 'no vertex with a second influence'
    at = view.get('byteOffset', 0) + acc.get('byteOffset', 0) + vertex * stride + size
    struct.pack_into('<H' if size == 2 else '<B', data, at, 7)
    buf['uri'] = head + ',' + base64.b64encode(bytes(data)).decode('ascii')
    acc.pop('max', None)  # the bounds would otherwise contradict the data
    acc.pop('min', None)
    return json.dumps(doc, indent=1).encode()


def bvh_channels(src):
    """01_01.bvh with LHipJoint claiming 6 channels: its motion rows hold 3 numbers fewer
    than the hierarchy asks for."""
    text = src.decode('ascii')
    i = text.index('JOINT LHipJoint')
    j = text.index('CHANNELS 3', i)
    return (text[:j] + 'CHANNELS 6 Xposition Yposition Zposition'
            + text[j + len('CHANNELS 3'):]).encode()


def bvh_short_row(src):
    """01_01.bvh with the last number of the last motion row gone."""
    lines = src.decode('ascii').rstrip('\n').split('\n')
    last = lines[-1].split()
    lines[-1] = ' '.join(last[:-1])
    return ('\n'.join(lines) + '\n').encode()


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__.split('\n\n')[1])
    out = sys.argv[1]
    models = sys.argv[2] if len(sys.argv) == 3 else '/usr/share/assimp/models'
    os.makedirs(out, exist_ok=True)
    fbx = read(models, 'FBX/animation_with_skeleton.fbx')
    gltf = read(models, 'glTF2/simple_skin/simple_skin.gltf')
    bvh = read(models, 'BVH/01_01.bvh')
    xfile = read(models, 'X/BCN_Epileptic.X')
    cases = [
        # assimp: NULL, "FBX-Tokenize (offset 0x3272) block offset is out of range"
        ('truncated.fbx', fbx[:len(fbx) // 2], 'binary FBX cut in half'),
        # assimp: NULL, "No suitable reader found for the file format of file ..." (the
        # glTF reader's CanRead parses the JSON)
        ('truncated.gltf', gltf[:len(gltf) // 2], 'glTF whose JSON is cut in half'),
        # assimp: NULL, "Cannot parse string "" as a real number: ..." (and it leaks the
        # partial scene: tests/lsan.supp)
        ('truncated.x', xfile[:len(xfile) // 2], 'text X file cut in half'),
        # assimp: NULL, "FBX-Parser unexpected end of file"; .gltf: "No suitable reader
        # found ..."; .bvh: "File is too small."
        ('empty.fbx', b'', 'empty file (.fbx)'),
        ('empty.gltf', b'', 'empty file (.gltf)'),
        ('empty.bvh', b'', 'empty file (.bvh)'),
        # assimp ACCEPTS it: glTF2Importer keeps an influence only `if (weight > 0 && bone <
        # map.size())`, so the out-of-range one is dropped without a word and vertex 2 is
        # left with one weight, 0.75 on nodes[1] (sum 0.75); nothing in the aiScene says so
        ('joint_out_of_range.gltf', gltf_bad_joint(gltf),
         'JOINTS_0 names joint 7 of a 2-joint skin, with a non-zero weight'),
        # assimp: NULL, "FILE:2940 - Unexpected end of file while trying to read a float"
        # (it reads the motion as one stream of numbers, not row by row: a short row is
        # noticed only because the numbers run out, and a short row balanced by a long one
        # would go through)
        ('channels_6_for_3.bvh', bvh_channels(bvh),
         'a joint claims 6 channels where the motion rows have 3'),
        # assimp: NULL, as above
        ('short_row.bvh', bvh_short_row(bvh), 'the last motion row lacks a number'),
    ]
    for name, data, why in cases:
        with open(os.path.join(out, name), 'wb') as f:
            f.write(data)
        print(f'{name}\t{why}')


if __name__ == '__main__':
    main()
