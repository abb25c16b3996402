#!/usr/bin/env python3
"""docs/grazing.png: where each technique fails, at `vkdemo --preset grazing`.

Renders parallax, steep, pom and displacement at 1280x720 and keeps, of each, the part of the
picture where its failure shows, magnified 2x without filtering so pixels stay pixels. Needs
python3-opencv (a documentation tool: the build and the tests do not). Usage, from the
repository root: scripts/make-grazing-figure.py [build/vkdemo]
"""
import os
import subprocess
import sys
import tempfile

import cv2
import numpy as np

VKDEMO = sys.argv[1] if len(sys.argv) > 1 else "build/vkdemo"
# mode, label, crop (x, y, width, height) in the 1280x720 render, chosen to frame the failure.
PANELS = [
    ("parallax", "parallax: stones smear along the view", (60, 340, 272, 153)),
    ("steep", "steep: the layers show as steps", (60, 340, 272, 153)),
    ("pom", "POM: the outline stays the mesh's", (690, 40, 272, 153)),
    ("displacement", "displacement: the rim's seam parts", (690, 40, 272, 153)),
]

tiles = []
with tempfile.TemporaryDirectory() as tmp:
    for mode, label, (x, y, w, h) in PANELS:
        out = os.path.join(tmp, mode + ".png")
        subprocess.run([VKDEMO, "--preset", "grazing", "--mode", mode, "-o", out], check=True, stdout=subprocess.DEVNULL)
        tile = cv2.resize(cv2.imread(out)[y:y + h, x:x + w], (2 * w, 2 * h), interpolation=cv2.INTER_NEAREST)
        cv2.rectangle(tile, (0, 0), (2 * w, 30), (20, 20, 20), -1)
        cv2.putText(tile, label, (8, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.7, (255, 255, 255), 1, cv2.LINE_AA)
        tiles.append(tile)
figure = np.vstack([np.hstack(tiles[:2]), np.hstack(tiles[2:])])
cv2.imwrite("docs/grazing.png", figure, [cv2.IMWRITE_PNG_COMPRESSION, 9])
print("wrote docs/grazing.png", figure.shape[1], "x", figure.shape[0], os.path.getsize("docs/grazing.png"), "bytes")
