import vector_math
import math

def sphere_intersection_point(ray, sphere):
	diff = vector_math.difference_point(ray.pt, sphere.center)
	a = vector_math.dot_vector(ray.dir, ray.dir)
	b = 2 * vector_math.dot_vector(diff, ray.dir)
	c = vector_math.dot_vector(diff, diff) - sphere.radius ** 2
	discriminant = b * b - 4 * a * c
	if discriminant < 0:
		return None
	root1 = (-b + math.sqrt(discriminant)) / (2 * a)
	root2 = (-b - math.sqrt(discriminant)) / (2 * a)
	if root1 >= 0 and root2 >= 0:
		t = min(root1, root2)
	elif root1 >= 0:
		t = root1
	elif root2 >= 0:
		t = root2
	else:
		return None
	return vector_math.translate_point(ray.pt, vector_math.scale_vector(ray.dir, t))

def find_intersection_points(sphere_list, ray):
	return [(s, sphere_intersection_point(ray, s)) for s in sphere_list if sphere_intersection_point(ray, s) is not None]

def sphere_normal_at_point(sphere, point):
	return vector_math.normalize_vector(vector_math.vector_from_to(sphere.center, point))
