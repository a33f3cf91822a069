from data import *
from cast import *

def main():
    eye = Point(0.0, 0.0, -14.0)
    spheres = [Sphere(Point(1.0, 1.0, 0.0), 2.0, Color(0.0, 0.0, 1.0),
                      Finish(0.2, 0.4, 0.5, 0.05)),
               Sphere(Point(0.5, 1.5, -3.0), 0.5, Color(1.0, 0.0, 0.0),
                      Finish(0.4, 0.4, 0.5, 0.05))]
    light = Light(Point(-100.0, 100.0, -100.0), Color(1.5, 1.5, 1.5))
    print("P3")
    print(512, 384)
    print(255)
    cast_all_rays(-10, 10, -7.5, 7.5, 512, 384, eye, spheres, Color(1.0, 1.0, 1.0), light)

main()
