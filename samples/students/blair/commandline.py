import data
import sys

usage = 'Usage: python ray_caster.py <filename> [-eye x y z] [-view min_x max_x min_y max_y width height] [-light x y z r g b] [-ambient r g b]'

def reader(argv):
	if len(argv) < 2:
		print(usage)
		quit()
	try:
		return open(argv[1], 'r')
	except IOError:
		print('Error: could not open', argv[1])
		quit()

def file_to_sphere_list(read):
	sphere_list = []
	counter = 0
	for i in read:
		line = i.split()
		counter += 1
		try:
			if len(line) != 11:
				raise IndexError
			n = [float(v) for v in line]
			sphere_list.append(data.Sphere(data.Point(n[0], n[1], n[2]), n[3], data.Color(n[4], n[5], n[6]), data.Finish(n[7], n[8], n[9], n[10])))
		except (IndexError, ValueError):
			print('malformed sphere on line  ' + str(counter) + '  ...  skipping')
	return sphere_list

def check(argv, flag, defaults):
	values = list(defaults)
	if flag in argv:
		i = argv.index(flag)
		for k in range(len(defaults)):
			try:
				values[k] = float(argv[i + 1 + k])
			except (IndexError, ValueError):
				pass
	return values
