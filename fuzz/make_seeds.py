#!/usr/bin/env python3
"""Seed corpora for the fuzz targets, one folder per target under fuzz/corpus/, made from the
files in ../shared/data and assets/ (read in place, never copied into the project) and small
synthetic files of each format. `cargo fuzz` starts from these folders, and the stable test in
tests/hostile/fuzz.rs runs every entry over the same seeds and their mutations.

Usage: python3 fuzz/make_seeds.py [OUT]   (OUT defaults to fuzz/corpus)
"""

import glob
import gzip
import io
import os
import struct
import sys
import zipfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "..", "shared", "data")
OUT = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "fuzz", "corpus")


def put(target, name, data):
    folder = os.path.join(OUT, target)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data)


def read(path):
    with open(path, "rb") as f:
        return f.read()


def osm_snippet():
    """The first nodes and ways of monaco.osm.gz, closed into a valid document."""
    text = gzip.decompress(read(os.path.join(DATA, "osm", "monaco.osm.gz"))).decode()
    head = text[:40_000]
    nodes = head[: head.rfind("</node>") + len("</node>")] if "</node>" in head else head
    ways_at = text.find("<way ")
    ways = text[ways_at : ways_at + 20_000]
    ways = ways[: ways.rfind("</way>") + len("</way>")]
    return (nodes + "\n" + ways + "\n</osm>\n").encode()


def varint(buf, i):
    """A protobuf varint at buf[i:]: its value and the index after it."""
    n, shift = 0, 0
    while True:
        b = buf[i]
        i += 1
        n |= (b & 0x7F) << shift
        shift += 7
        if b < 0x80:
            return n, i


def pbf_head(data, blobs):
    """The first `blobs` blobs of a PBF file (its header block and some data): a valid,
    smaller file, since a PBF is a sequence of length-prefixed blobs."""
    at = 0
    for _ in range(blobs):
        if at + 4 > len(data):
            break
        size = struct.unpack(">I", data[at : at + 4])[0]
        header = data[at + 4 : at + 4 + size]
        # BlobHeader: field 3 (datasize) is a varint after the tag byte 0x18.
        i, datasize = 0, 0
        while i < len(header):
            tag = header[i]
            n, i = varint(header, i + 1)
            if tag & 7 == 2:
                i += n
            elif tag >> 3 == 3:
                datasize = n
        at += 4 + size + datasize
    return data[:at]


def tiff(width, height, values):
    """A little-endian Float32 GeoTIFF in UTM 31N."""
    data = b"".join(struct.pack("<f", v) for v in values)
    scale = struct.pack("<3d", 100.0, 100.0, 0.0)
    tie = struct.pack("<6d", 0, 0, 0, 330_000.0, 4_703_200.0, 0)
    keys = struct.pack("<12H", 1, 1, 0, 2, 1024, 0, 1, 1, 3072, 0, 1, 32631)
    entries = 13
    extra = 8 + 2 + entries * 12 + 4
    scale_at, tie_at = extra, extra + len(scale)
    keys_at = tie_at + len(tie)
    data_at = keys_at + len(keys)
    table = [
        (256, 4, 1, width),
        (257, 4, 1, height),
        (258, 3, 1, 32),
        (259, 3, 1, 1),
        (262, 3, 1, 1),
        (273, 4, 1, data_at),
        (277, 3, 1, 1),
        (278, 4, 1, height),
        (279, 4, 1, len(data)),
        (339, 3, 1, 3),
        (33550, 12, 3, scale_at),
        (33922, 12, 6, tie_at),
        (34735, 3, len(keys) // 2, keys_at),
    ]
    out = b"II*\0" + struct.pack("<I", 8) + struct.pack("<H", entries)
    for tag, kind, count, value in table:
        if kind == 3 and count == 1:
            out += struct.pack("<HHIHH", tag, kind, count, value, 0)
        else:
            out += struct.pack("<HHII", tag, kind, count, value)
    return out + struct.pack("<I", 0) + scale + tie + keys + data


def main():
    for path in sorted(glob.glob(os.path.join(DATA, "movingai", "*", "*.map"))):
        data = read(path)
        if len(data) <= 70_000:
            put("movingai_map", os.path.basename(path), data)
    put("movingai_map", "tiny.map", b"type octile\nheight 2\nwidth 3\nmap\n.@G\nTS.\n")
    for path in sorted(glob.glob(os.path.join(DATA, "movingai", "*", "*.scen")))[:8]:
        lines = read(path).split(b"\n")[:40]
        put("movingai_scen", os.path.basename(path), b"\n".join(lines) + b"\n")

    for path in glob.glob(os.path.join(ROOT, "assets", "*.png")):
        put("mask_image", os.path.basename(path), read(path))
    for path in glob.glob(os.path.join(ROOT, "assets", "scenarios", "*.toml")):
        put("scenario_toml", os.path.basename(path), read(path))
    put(
        "scenario_toml",
        "small.toml",
        b'[map]\nkind = "generated"\nsize = 64\n[fire]\nmodel = "rothermel"\n'
        b"[[weather]]\ntime_s = 0\nwind_speed_mps = 3\nwind_from_deg = 200\n",
    )

    snippet = osm_snippet()
    put("osm_xml", "monaco_head.osm", snippet)
    put("osm_gz", "monaco_head.osm.gz", gzip.compress(snippet))
    pbf = read(os.path.join(DATA, "osm", "andorra.osm.pbf"))
    # The whole file takes a tenth of a second a run: its first blobs exercise the same code.
    put("osm_pbf", "andorra_head.osm.pbf", pbf_head(pbf, 3))

    put("dem_zip", "N42E001.hgt.zip", read(os.path.join(DATA, "dem", "N42E001.hgt.zip")))
    tile = bytearray(1201 * 1201 * 2)
    for i in range(0, len(tile), 2):
        struct.pack_into(">h", tile, i, (i // 2) % 3000)
    struct.pack_into(">h", tile, 1000, -32768)
    put("dem_hgt", "N42E001.hgt", bytes(tile))
    packed = io.BytesIO()
    with zipfile.ZipFile(packed, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("N42E001.hgt", bytes(tile))
    put("dem_zip", "synthetic.hgt.zip", packed.getvalue())
    put(
        "dem_asc",
        "corner.asc",
        b"ncols 4\nnrows 3\nxllcorner 330000\nyllcorner 4700000\ncellsize 1000\n"
        b"NODATA_value -9999\n1 2 3 4\n5 -9999 7 8\n9 10 11 12\n",
    )
    put(
        "dem_asc",
        "degrees.asc",
        b"ncols 3\nnrows 3\nxllcenter 0.9\nyllcenter 42.4\ncellsize 0.1\n1 2 3\n4 5 6\n7 8 9\n",
    )

    put("geotiff", "utm.tif", tiff(4, 3, [float(i) for i in range(12)]))
    put("geotiff", "G90292.tif", read(os.path.join(DATA, "sentinel2", "G90292_20230514.tif")))
    put(
        "sidecar_json",
        "utm31.geo.json",
        b'{"crs":"EPSG:32631","zone":{"number":31,"north":true},"west_easting_m":370000.0,'
        b'"north_northing_m":4720000.0,"cell_size_m":10.0,"width":64,"height":64}',
    )
    for target in sorted(os.listdir(OUT)):
        files = os.listdir(os.path.join(OUT, target))
        print(f"{target}: {len(files)} seeds")


if __name__ == "__main__":
    main()
