import cast
import data
import sys
import commandline

read = commandline.reader(sys.argv)
sphere_list = commandline.file_to_sphere_list(read)
ex, ey, ez = commandline.check(sys.argv, '-eye', [0.0, 0.0, -14.0])
min_x, max_x, min_y, max_y, width, height = commandline.check(sys.argv, '-view', [-10, 10, -7.5, 7.5, 512, 384])
lx, ly, lz, lr, lg, lb = commandline.check(sys.argv, '-light', [-100.0, 100.0, -100.0, 1.5, 1.5, 1.5])
ar, ag, ab = commandline.check(sys.argv, '-ambient', [1.0, 1.0, 1.0])
cast.cast_all_rays(min_x, max_x, min_y, max_y, int(width), int(height), data.Point(ex, ey, ez), sphere_list, data.Color(ar, ag, ab), data.Light(data.Point(lx, ly, lz), data.Color(lr, lg, lb)))
