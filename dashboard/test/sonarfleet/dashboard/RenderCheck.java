package sonarfleet.dashboard;

import java.awt.geom.AffineTransform;
import java.awt.image.BufferedImage;
import java.io.ByteArrayOutputStream;
import java.io.DataOutputStream;
import java.io.File;
import java.lang.reflect.Array;
import java.lang.reflect.Field;
import java.lang.reflect.Modifier;
import javax.imageio.ImageIO;
import lcm.lcm.LCMEncodable;
import sonarfleet.ground_truth_t;
import sonarfleet.particle_cloud_t;
import sonarfleet.path_t;
import sonarfleet.pose2d_t;
import sonarfleet.robot_status_t;
import sonarfleet.sonar_reading_t;
import sonarfleet.sonar_scan_t;

/**
 * Headless test of the fleet view: messages encoded with the types jar go through FleetModel's
 * decoding and are drawn; the check looks at the pixels where each thing must be. Usage:
 * RenderCheck MAP.yaml ROBOT_MODEL.yaml [OUT.png]. Exit 0 when every check passes.
 */
public final class RenderCheck {
  static int failures = 0;

  static void check(boolean ok, String what) {
    System.out.println((ok ? "ok   " : "FAIL ") + what);
    if (!ok) ++failures;
  }

  /** Fills every null field (strings "", nested types, arrays of length 0) so that encode works. */
  static <T> T filled(T o) throws Exception {
    for (Field f : o.getClass().getFields()) {
      if (Modifier.isStatic(f.getModifiers())) continue;
      Class<?> t = f.getType();
      if (t == String.class && f.get(o) == null) {
        f.set(o, "");
      } else if (t.isArray()) {
        Object a = f.get(o);
        if (a == null) f.set(o, a = Array.newInstance(t.getComponentType(), 0));
        if (!t.getComponentType().isPrimitive()) {
          for (int i = 0; i < Array.getLength(a); ++i) {
            if (Array.get(a, i) == null) Array.set(a, i, filled(t.getComponentType().getConstructor().newInstance()));
          }
        }
      } else if (LCMEncodable.class.isAssignableFrom(t) && f.get(o) == null) {
        f.set(o, filled(t.getConstructor().newInstance()));
      }
    }
    return o;
  }

  static byte[] encode(LCMEncodable m) throws Exception {
    ByteArrayOutputStream b = new ByteArrayOutputStream();
    m.encode(new DataOutputStream(b));
    return b.toByteArray();
  }

  static pose2d_t pose(double x, double y, double th) {
    pose2d_t p = new pose2d_t();
    p.x_m = x;
    p.y_m = y;
    p.theta_rad = th;
    return p;
  }

  /** Pixels within r of (px, py) whose colour is within tol of c. */
  static int near(BufferedImage img, double[] p, int r, java.awt.Color c, int tol) {
    int n = 0;
    for (int y = (int) p[1] - r; y <= (int) p[1] + r; ++y) {
      for (int x = (int) p[0] - r; x <= (int) p[0] + r; ++x) {
        if (x < 0 || y < 0 || x >= img.getWidth() || y >= img.getHeight()) continue;
        int rgb = img.getRGB(x, y);
        int dr = Math.abs(((rgb >> 16) & 0xff) - c.getRed());
        int dg = Math.abs(((rgb >> 8) & 0xff) - c.getGreen());
        int db = Math.abs((rgb & 0xff) - c.getBlue());
        if (dr + dg + db <= tol) ++n;
      }
    }
    return n;
  }

  public static void main(String[] args) throws Exception {
    GridMap map = MapLoader.load(args[0]);
    SonarMounts mounts = SonarMounts.load(args[1]);
    check(mounts.poses.length == 8 && Math.abs(mounts.poses[2][2] - Math.PI / 2) < 1e-9, "8 sonar mounts, #2 at 90 deg");
    FleetModel model = new FleetModel(map, mounts);
    double cx = map.originX + map.widthM() * 0.3, cy = map.originY + map.heightM() * 0.5;
    double[][] at = {{cx, cy, 0.0}, {map.originX + map.widthM() * 0.7, cy, Math.PI / 2}};
    for (int i = 0; i < 2; ++i) {
      String id = "r" + i;
      robot_status_t s = filled(new robot_status_t());
      s.robot_id = id;
      s.pose = pose(at[i][0], at[i][1], at[i][2]);
      s.covariance[0] = 0.04;  // 0.2 m sigma in x, 0.1 m in y: a 2-sigma ellipse 0.8 m x 0.4 m
      s.covariance[4] = 0.01;
      s.localization_state = robot_status_t.LOC_LOCALIZED;
      s.navigation_state = robot_status_t.NAV_FOLLOWING;
      s.error_code = robot_status_t.ERROR_NONE;
      model.handle("STATUS_" + id, encode(s));
      ground_truth_t g = filled(new ground_truth_t());
      g.robot_id = id;
      g.pose = pose(at[i][0] + 0.5, at[i][1] - 0.5, at[i][2]);
      model.handle("GROUND_TRUTH_" + id, encode(g));
    }
    particle_cloud_t pc = filled(new particle_cloud_t());
    pc.num_particles = 200;
    pc.x_m = new float[200];
    pc.y_m = new float[200];
    pc.theta_rad = new float[200];
    pc.weight = new float[200];
    for (int k = 0; k < 200; ++k) {
      pc.x_m[k] = (float) (at[0][0] + 0.8 * Math.cos(k));  // a ring 0.8 m around r0
      pc.y_m[k] = (float) (at[0][1] + 0.8 * Math.sin(k));
      pc.weight[k] = 1f / 200;
    }
    model.handle("PARTICLES_r0", encode(pc));
    path_t path = filled(new path_t());
    path.num_poses = 2;
    path.poses = new pose2d_t[] {pose(at[0][0], at[0][1], 0), pose(at[0][0], at[0][1] + 1.5, 0)};
    model.handle("PATH_r0", encode(path));
    sonar_scan_t scan = filled(new sonar_scan_t());
    scan.max_range_m = 4.0;
    scan.half_angle_rad = Math.toRadians(15);
    scan.num_readings = 1;
    sonar_reading_t rd = new sonar_reading_t();
    rd.index = 0;  // forward, echo at 1.2 m
    rd.range_m = 1.2;
    rd.status = sonar_reading_t.SONAR_VALID;
    scan.readings = new sonar_reading_t[] {rd};
    model.handle("SONAR_r0", encode(scan));
    sonarfleet.task_status_t ts = filled(new sonarfleet.task_status_t());
    ts.task_id = "t1";
    ts.state = sonarfleet.task_status_t.TASK_ACTIVE;
    ts.task.target = pose(at[1][0], at[1][1] - 2.0, 0);
    model.handle("TASK_STATUS", encode(ts));
    sonarfleet.task_status_t done = filled(new sonarfleet.task_status_t());
    done.task_id = "t0";
    done.state = sonarfleet.task_status_t.TASK_SUCCEEDED;
    done.task.target = pose(at[1][0], at[1][1] + 2.0, 0);
    model.handle("TASK_STATUS", encode(done));
    model.handle("STATUS_r1", new byte[] {1, 2, 3});  // garbage: counted, not thrown
    check(model.rejected() == 1, "a message that does not decode is counted (" + model.rejected() + ")");
    check(model.robots().size() == 2, "2 robots");

    FleetView view = new FleetView(model);
    int w = 900, h = 600;
    BufferedImage img = view.render(w, h);
    if (args.length > 2) ImageIO.write(img, "png", new File(args[2]));
    AffineTransform t = FleetView.worldToPixel(model, w, h);
    java.awt.Color c0 = FleetView.robotColor(0), c1 = FleetView.robotColor(1);
    double[] p0 = new double[2], p1 = new double[2], part = new double[2], goal = new double[2], echo = new double[2];
    t.transform(new double[] {at[0][0], at[0][1]}, 0, p0, 0, 1);
    t.transform(new double[] {at[1][0], at[1][1]}, 0, p1, 0, 1);
    t.transform(new double[] {at[0][0] - 0.8, at[0][1]}, 0, part, 0, 1);
    t.transform(new double[] {at[0][0], at[0][1] + 1.5}, 0, goal, 0, 1);
    // sonar 0 sits 0.15 m ahead of r0, the echo arc 1.2 m further.
    t.transform(new double[] {at[0][0] + 0.15 + 1.2, at[0][1]}, 0, echo, 0, 1);
    check(near(img, p0, 3, c0, 30) > 10, "r0 drawn at its estimated pose");
    check(near(img, p1, 3, c1, 30) > 10, "r1 drawn at its estimated pose");
    check(near(img, p0, 3, c1, 30) == 0, "r1's colour not at r0");
    check(near(img, part, 3, c0, 200) > 0, "r0's particles on their ring");
    check(near(img, goal, 7, c0, 30) > 4, "r0's goal cross at the end of its path");
    check(near(img, echo, 3, c0, 30) > 2, "r0's sonar 0 echo arc at 1.35 m ahead");
    double[] truth = new double[2];
    t.transform(new double[] {at[0][0] + 0.5, at[0][1] - 0.5}, 0, truth, 0, 1);
    check(near(img, truth, 40, new java.awt.Color(90, 90, 90), 20) > 10, "r0's ground truth ring");
    double[] task = new double[2], doneTask = new double[2];
    t.transform(new double[] {at[1][0], at[1][1] - 2.0}, 0, task, 0, 1);
    t.transform(new double[] {at[1][0], at[1][1] + 2.0}, 0, doneTask, 0, 1);
    java.awt.Color taskColor = new java.awt.Color(150, 60, 200);
    check(near(img, task, 7, taskColor, 30) > 10, "the active task's target square");
    check(near(img, doneTask, 7, taskColor, 30) == 0, "no square for a finished task");
    check(model.tasks().size() == 2, "2 tasks known");
    // Nothing drawn without messages: only map and sidebar.
    BufferedImage empty = new FleetView(new FleetModel(map, mounts)).render(w, h);
    check(near(empty, p0, 3, c0, 30) == 0, "an empty model draws no robot");
    if (failures > 0) {
      System.out.println(failures + " checks failed");
      System.exit(1);
    }
    System.out.println("all checks passed");
  }
}
