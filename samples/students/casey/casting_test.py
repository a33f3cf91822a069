import sys
from data import Point, Sphere, Color, Finish, Light
from cast import cast_all_rays


def main():
    spheres = [Sphere(Point(1.0, 1.0, 0.0), 2.0, Color(0.0, 0.0, 1.0), Finish(0.2, 0.4, 0.5, 0.05)),
               Sphere(Point(0.5, 1.5, -3.0), 0.5, Color(1.0, 0.0, 0.0), Finish(0.4, 0.4, 0.5, 0.05))]
    sys.stdout.write('P3\n512 384\n255\n')
    cast_all_rays(-10.0, 10.0, -7.5, 7.5, 512, 384, Point(0.0, 0.0, -14.0), spheres,
                  Color(1.0, 1.0, 1.0),
                  Light(Point(-100.0, 100.0, -100.0), Color(1.5, 1.5, 1.5)), sys.stdout)


if __name__ == '__main__':
    main()
