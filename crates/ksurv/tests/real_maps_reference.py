"""Independent reference counts for ksurv's ROS and OSM loaders, asserted in real_maps.rs.

Written without looking at ksurv's numbers, from the rules in real_maps.rs's module doc.
Run: python3 -m venv v && v/bin/pip install osmium numpy pillow && v/bin/python real_maps_reference.py
(reads the repository's data/ folder, found relative to this file).
"""
import gzip, math, os, sys
import xml.etree.ElementTree as ET
import numpy as np
import osmium

R = 6371008.8
DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "data")

def hav(a, b):
    la1, la2 = math.radians(a[1]), math.radians(b[1])
    dla = la2 - la1
    dlo = math.radians(b[0] - a[0])
    h = math.sin(dla / 2) ** 2 + math.cos(la1) * math.cos(la2) * math.sin(dlo / 2) ** 2
    return 2 * R * math.asin(min(1.0, math.sqrt(h)))

def keep(tags):
    return "highway" in tags and tags.get("area") != "yes" and tags["highway"] not in ("construction", "proposed")

def graph_counts(nodes, ways, spacings):
    verts, edges = set(), set()
    for refs in ways:
        present = [r if r in nodes else None for r in refs]
        for r in present:
            if r is not None:
                verts.add(r)
        for a, b in zip(present, present[1:]):
            if a is not None and b is not None and a != b:
                edges.add((min(a, b), max(a, b)))
    out = {None: (len(verts), len(edges))}
    for s in spacings:
        extra = 0
        for a, b in edges:
            L = hav(nodes[a], nodes[b])
            extra += max(1, math.ceil(L / s)) - 1
        out[s] = (len(verts) + extra, len(edges) + extra)
    lons = [nodes[v][0] for v in verts]; lats = [nodes[v][1] for v in verts]
    centre = ((min(lons) + max(lons)) / 2, (min(lats) + max(lats)) / 2)
    total = sum(hav(nodes[a], nodes[b]) for a, b in edges)
    zero = sum(1 for a, b in edges if nodes[a] == nodes[b])
    return out, centre, (total, zero)

def from_xml(f):
    nodes, ways = {}, []
    for ev, el in ET.iterparse(f):
        if el.tag == "node":
            nodes[int(el.get("id"))] = (float(el.get("lon")), float(el.get("lat")))
        elif el.tag == "way":
            tags = {t.get("k"): t.get("v") for t in el.findall("tag")}
            if keep(tags):
                ways.append([int(n.get("ref")) for n in el.findall("nd")])
            el.clear()
    return nodes, ways

class H(osmium.SimpleHandler):
    def __init__(self):
        super().__init__(); self.nodes = {}; self.ways = []
    def node(self, n):
        self.nodes[n.id] = (n.location.lon, n.location.lat)
    def way(self, w):
        tags = {t.k: t.v for t in w.tags}
        if keep(tags):
            self.ways.append([n.ref for n in w.nodes])

def from_osmium(path):
    h = H(); h.apply_file(path); return h.nodes, h.ways

S = [10.0, 25.0]
for name, (nodes, ways) in [
    ("bautzen.osm (ElementTree)", from_xml(f"{DATA}/osm/bautzen.osm")),
    ("bautzen.osm (osmium)", from_osmium(f"{DATA}/osm/bautzen.osm")),
    ("monaco.osm.gz (ElementTree)", from_xml(gzip.open(f"{DATA}/osm/monaco.osm.gz"))),
    ("monaco.osm.gz (osmium)", from_osmium(f"{DATA}/osm/monaco.osm.gz")),
    ("andorra.osm.pbf (osmium)", from_osmium(f"{DATA}/osm/andorra.osm.pbf")),
]:
    missing = sum(1 for w in ways for r in w if r not in nodes)
    out, centre, total = graph_counts(nodes, ways, S)
    print(name, "ways", len(ways), "missing refs", missing, "counts", out, "centre", centre, "total m %.3f, zero-length edges %d" % total)

# ROS (PGM P5, 8-bit), map_server trinary: free iff (255 - v) / 255 < free_thresh
def pgm(path):
    data = open(path, "rb").read()
    toks, i = [], 0
    while len(toks) < 4:
        while data[i:i+1].isspace(): i += 1
        if data[i:i+1] == b"#":
            while data[i:i+1] != b"\n": i += 1
            continue
        j = i
        while not data[j:j+1].isspace(): j += 1
        toks.append(data[i:j]); i = j
    i += 1
    w, h, mx = int(toks[1]), int(toks[2]), int(toks[3])
    return np.frombuffer(data[i:i + w * h], dtype=np.uint8).reshape(h, w)

for path, ft in [(f"{DATA}/ros/turtlebot3/map.pgm", 0.196), (f"{DATA}/ros/nav2/depot.pgm", 0.25)]:
    img = pgm(path)
    free = (255.0 - img.astype(float)) / 255.0 < ft
    e4 = int((free[:, 1:] & free[:, :-1]).sum() + (free[1:, :] & free[:-1, :]).sum())
    d1 = free[1:, 1:] & free[:-1, :-1] & free[:-1, 1:] & free[1:, :-1]
    d2 = free[1:, :-1] & free[:-1, 1:] & free[:-1, :-1] & free[1:, 1:]
    e8 = e4 + int(d1.sum() + d2.sum())
    vals, cnt = np.unique(img, return_counts=True)
    print(path, img.shape, "free", int(free.sum()), "e4", e4, "e8", e8, "values", dict(zip(vals.tolist(), cnt.tolist())))
    # also via Pillow
    from PIL import Image
    im = np.array(Image.open(path))
    assert (im == img).all()
