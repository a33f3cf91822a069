import io
import sys
from contextlib import redirect_stdout
from cast import cast_all_rays
from commandline import numbers_after, spheres_in
from data import *

USAGE = ("usage: python ray_caster.py <filename> [-eye x y z] "
         "[-view min_x max_x min_y max_y width height] [-light x y z r g b] [-ambient r g b]")

if len(sys.argv) < 2:
    sys.exit(USAGE)
try:
    spheres = spheres_in(sys.argv[1])
except OSError:
    sys.exit("cannot read " + sys.argv[1])
args = sys.argv[2:]
eye = Point(*numbers_after(args, "-eye", [0.0, 0.0, -14.0]))
view = numbers_after(args, "-view", [-10.0, 10.0, -7.5, 7.5, 512, 384])
l = numbers_after(args, "-light", [-100.0, 100.0, -100.0, 1.5, 1.5, 1.5])
a = numbers_after(args, "-ambient", [1.0, 1.0, 1.0])
text = io.StringIO()
with redirect_stdout(text):
    cast_all_rays(view[0], view[1], view[2], view[3], int(view[4]), int(view[5]), eye,
                  spheres, Color(*a), Light(Point(*l[:3]), Color(*l[3:])))
out = open("image.ppm", "w")
out.write("P3\n%d %d\n255\n" % (int(view[4]), int(view[5])))
out.write(text.getvalue())
