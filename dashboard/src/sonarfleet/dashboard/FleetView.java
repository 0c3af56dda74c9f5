package sonarfleet.dashboard;

import java.awt.BasicStroke;
import java.awt.Color;
import java.awt.Dimension;
import java.awt.Font;
import java.awt.Graphics;
import java.awt.Graphics2D;
import java.awt.RenderingHints;
import java.awt.geom.AffineTransform;
import java.awt.geom.Arc2D;
import java.awt.geom.Ellipse2D;
import java.awt.geom.Line2D;
import java.awt.geom.Path2D;
import java.awt.image.BufferedImage;
import java.util.List;
import java.util.Map;
import javax.swing.JPanel;
import sonarfleet.robot_status_t;
import sonarfleet.sonar_reading_t;
import sonarfleet.task_status_t;

/**
 * Draws a FleetModel: the occupancy map, per robot its particle cloud, planned path and goal,
 * true pose and trail (simulator), estimated pose with its 2-sigma covariance ellipse, sonar
 * cones (filled to the echo, outlined when there is none) and its states; task list on the right.
 */
public final class FleetView extends JPanel {
  public static final Color BACKGROUND = new Color(40, 44, 52);
  static final Color[] ROBOT_COLORS = {new Color(230, 60, 60), new Color(40, 140, 240), new Color(40, 180, 80),
      new Color(240, 160, 20), new Color(170, 80, 220), new Color(20, 190, 190), new Color(220, 80, 160),
      new Color(140, 120, 60)};
  static final int SIDEBAR = 230;

  private final FleetModel model;
  private BufferedImage mapImage;
  private GridMap imageOf;

  public FleetView(FleetModel model) {
    this.model = model;
    setBackground(BACKGROUND);
    setPreferredSize(new Dimension(900, 600));
  }

  public static Color robotColor(int i) { return ROBOT_COLORS[i % ROBOT_COLORS.length]; }

  @Override
  protected void paintComponent(Graphics g0) {
    super.paintComponent(g0);
    Graphics2D g = (Graphics2D) g0.create();
    g.setRenderingHint(RenderingHints.KEY_ANTIALIASING, RenderingHints.VALUE_ANTIALIAS_ON);
    model.read(m -> paintModel(g, m, getWidth(), getHeight()));
    g.dispose();
  }

  /** Renders into an image (for snapshots and tests; no display needed). */
  public BufferedImage render(int width, int height) {
    BufferedImage img = new BufferedImage(width, height, BufferedImage.TYPE_INT_RGB);
    Graphics2D g = img.createGraphics();
    g.setColor(BACKGROUND);
    g.fillRect(0, 0, width, height);
    g.setRenderingHint(RenderingHints.KEY_ANTIALIASING, RenderingHints.VALUE_ANTIALIAS_ON);
    model.read(m -> paintModel(g, m, width, height));
    g.dispose();
    return img;
  }

  /** The world-to-pixel transform used for the last paint of a w x h view (map bounds, or robots'). */
  static AffineTransform worldToPixel(FleetModel m, int w, int h) {
    double x0, y0, x1, y1;
    GridMap map = m.map();
    if (map != null) {
      x0 = map.originX;
      y0 = map.originY;
      x1 = x0 + map.widthM();
      y1 = y0 + map.heightM();
    } else {
      x0 = -5; y0 = -5; x1 = 5; y1 = 5;
      for (FleetModel.Robot r : m.robots().values()) {
        double[] p = pose(r);
        if (p == null) continue;
        x0 = Math.min(x0, p[0] - 2); y0 = Math.min(y0, p[1] - 2);
        x1 = Math.max(x1, p[0] + 2); y1 = Math.max(y1, p[1] + 2);
      }
    }
    int vw = Math.max(50, w - SIDEBAR - 20);
    int vh = Math.max(50, h - 40);
    double s = Math.min(vw / (x1 - x0), vh / (y1 - y0));
    AffineTransform t = new AffineTransform();
    t.translate(10 + (vw - s * (x1 - x0)) / 2, 30 + vh - (vh - s * (y1 - y0)) / 2);
    t.scale(s, -s);
    t.translate(-x0, -y0);
    return t;
  }

  /** The pose to draw a robot at: the estimate if any, else the truth; null if neither. */
  static double[] pose(FleetModel.Robot r) {
    if (r.status != null) return new double[] {r.status.pose.x_m, r.status.pose.y_m, r.status.pose.theta_rad};
    if (r.truth != null) return new double[] {r.truth.pose.x_m, r.truth.pose.y_m, r.truth.pose.theta_rad};
    return null;
  }

  private void paintModel(Graphics2D g, FleetModel m, int w, int h) {
    AffineTransform t = worldToPixel(m, w, h);
    double px = t.getScaleX();  // pixels per metre
    GridMap map = m.map();
    if (map != null) {
      if (imageOf != map) {
        mapImage = map.toImage();
        imageOf = map;
      }
      AffineTransform it = new AffineTransform(t);
      it.translate(map.originX, map.originY + map.heightM());
      it.scale(map.resolutionM, -map.resolutionM);
      g.drawImage(mapImage, it, null);
    }
    drawTasks(g, m, t);
    int i = 0;
    for (FleetModel.Robot r : m.robots().values()) drawRobot(g, m, r, robotColor(i++), t, px);
    drawSidebar(g, m, w, h);
  }

  /** Unfinished tasks' targets: an open square with the task id (finished ones are left out). */
  private static void drawTasks(Graphics2D g, FleetModel m, AffineTransform t) {
    g.setFont(new Font(Font.SANS_SERIF, Font.PLAIN, 11));
    for (task_status_t ts : m.tasks().values()) {
      if (ts.task == null || ts.task.target == null || ts.state >= task_status_t.TASK_SUCCEEDED) continue;
      double[] d = new double[2];
      t.transform(new double[] {ts.task.target.x_m, ts.task.target.y_m}, 0, d, 0, 1);
      g.setColor(new Color(150, 60, 200));
      g.setStroke(new BasicStroke(2f));
      g.drawRect((int) d[0] - 6, (int) d[1] - 6, 12, 12);
      g.drawString(ts.task_id + " " + taskName(ts.state), (int) d[0] + 9, (int) d[1] + 4);
    }
  }

  private static Path2D polyline(List<double[]> pts, AffineTransform t) {
    Path2D p = new Path2D.Double();
    boolean first = true;
    for (double[] q : pts) {
      double[] d = new double[2];
      t.transform(q, 0, d, 0, 1);
      if (first) p.moveTo(d[0], d[1]); else p.lineTo(d[0], d[1]);
      first = false;
    }
    return p;
  }

  private void drawRobot(Graphics2D g, FleetModel m, FleetModel.Robot r, Color c, AffineTransform t, double px) {
    Color faint = new Color(c.getRed(), c.getGreen(), c.getBlue(), 90);
    // Particles.
    if (r.particles != null) {
      g.setColor(faint);
      double[] d = new double[2];
      for (int k = 0; k < r.particles.num_particles; ++k) {
        t.transform(new double[] {r.particles.x_m[k], r.particles.y_m[k]}, 0, d, 0, 1);
        g.fillRect((int) d[0] - 1, (int) d[1] - 1, 2, 2);
      }
    }
    // True trail (thin grey) and estimated trail (thin colour).
    if (r.truthTrail.size() > 1) {
      g.setColor(new Color(120, 120, 120));
      g.setStroke(new BasicStroke(1.5f));
      g.draw(polyline(r.truthTrail, t));
    }
    if (r.estimateTrail.size() > 1) {
      g.setColor(faint);
      g.setStroke(new BasicStroke(1f));
      g.draw(polyline(r.estimateTrail, t));
    }
    // Planned path and its goal.
    if (r.path != null && r.path.num_poses > 0) {
      Path2D p = new Path2D.Double();
      double[] d = new double[2];
      for (int k = 0; k < r.path.num_poses; ++k) {
        t.transform(new double[] {r.path.poses[k].x_m, r.path.poses[k].y_m}, 0, d, 0, 1);
        if (k == 0) p.moveTo(d[0], d[1]); else p.lineTo(d[0], d[1]);
      }
      g.setColor(c);
      g.setStroke(new BasicStroke(1.5f, BasicStroke.CAP_ROUND, BasicStroke.JOIN_ROUND, 1f, new float[] {6f, 4f}, 0f));
      g.draw(p);
      g.setStroke(new BasicStroke(2f));
      int gx = (int) d[0], gy = (int) d[1];
      g.drawLine(gx - 6, gy - 6, gx + 6, gy + 6);
      g.drawLine(gx - 6, gy + 6, gx + 6, gy - 6);
    }
    for (double[] col : r.collisions) {
      double[] d = new double[2];
      t.transform(col, 0, d, 0, 1);
      g.setColor(Color.MAGENTA);
      g.setStroke(new BasicStroke(2f));
      g.draw(new Ellipse2D.Double(d[0] - 5, d[1] - 5, 10, 10));
    }
    double radius = m.radius(r);
    // Ground truth: a grey ring with a heading tick.
    if (r.truth != null) {
      drawBody(g, t, r.truth.pose.x_m, r.truth.pose.y_m, r.truth.pose.theta_rad, radius, px,
          new Color(90, 90, 90), false);
    }
    double[] est = r.status != null ? new double[] {r.status.pose.x_m, r.status.pose.y_m, r.status.pose.theta_rad} : null;
    double[] at = est != null ? est : r.truth != null ? new double[] {r.truth.pose.x_m, r.truth.pose.y_m, r.truth.pose.theta_rad} : null;
    if (at == null) return;
    // Sonar cones from where the robot is believed (or known) to be.
    double[][] mounts = m.mounts(r);
    for (FleetModel.SonarHit s : r.sonar.values()) {
      if (s.index < 0 || s.index >= mounts.length) continue;
      double[] mt = mounts[s.index];
      double cx = at[0] + Math.cos(at[2]) * mt[0] - Math.sin(at[2]) * mt[1];
      double cy = at[1] + Math.sin(at[2]) * mt[0] + Math.cos(at[2]) * mt[1];
      double heading = at[2] + mt[2];
      boolean echo = s.status == sonar_reading_t.SONAR_VALID;
      double range = echo ? s.rangeM : r.sonarMaxRangeM;
      double[] d = new double[2];
      t.transform(new double[] {cx, cy}, 0, d, 0, 1);
      double rp = range * px;
      double deg = Math.toDegrees(r.sonarHalfAngleRad);
      Arc2D arc = new Arc2D.Double(d[0] - rp, d[1] - rp, 2 * rp, 2 * rp, Math.toDegrees(heading) - deg, 2 * deg,
          Arc2D.PIE);
      if (echo) {
        g.setColor(new Color(c.getRed(), c.getGreen(), c.getBlue(), 60));
        g.fill(arc);
        g.setColor(c);
        g.setStroke(new BasicStroke(2f));
        Arc2D edge = new Arc2D.Double(d[0] - rp, d[1] - rp, 2 * rp, 2 * rp, Math.toDegrees(heading) - deg, 2 * deg,
            Arc2D.OPEN);
        g.draw(edge);
      } else {
        g.setColor(new Color(c.getRed(), c.getGreen(), c.getBlue(), 40));
        g.setStroke(new BasicStroke(1f));
        g.draw(arc);
      }
    }
    if (est != null) {
      // 2-sigma ellipse of the (x, y) covariance.
      double a = r.status.covariance[0], b = r.status.covariance[1], d2 = r.status.covariance[4];
      if (Double.isFinite(a) && Double.isFinite(b) && Double.isFinite(d2) && a >= 0 && d2 >= 0) {
        double tr = (a + d2) / 2, det = Math.sqrt(Math.max(0, (a - d2) * (a - d2) / 4 + b * b));
        double l1 = tr + det, l2 = Math.max(0, tr - det);
        double ang = Math.atan2(l1 - a, b == 0 ? 1e-12 : b);
        if (b == 0) ang = a >= d2 ? 0 : Math.PI / 2;
        double[] ctr = new double[2];
        t.transform(new double[] {est[0], est[1]}, 0, ctr, 0, 1);
        double ra = 2 * Math.sqrt(l1) * px, rb = 2 * Math.sqrt(l2) * px;
        ra = Math.min(ra, 4000);
        rb = Math.min(rb, 4000);
        Graphics2D ge = (Graphics2D) g.create();
        ge.translate(ctr[0], ctr[1]);
        ge.rotate(-ang);
        ge.setColor(c);
        ge.setStroke(new BasicStroke(1.5f));
        ge.draw(new Ellipse2D.Double(-ra, -rb, 2 * ra, 2 * rb));
        ge.dispose();
      }
      boolean localized = r.status.localization_state == robot_status_t.LOC_LOCALIZED;
      drawBody(g, t, est[0], est[1], est[2], radius, px, c, localized);
    }
    double[] d = new double[2];
    t.transform(new double[] {at[0], at[1]}, 0, d, 0, 1);
    g.setFont(new Font(Font.SANS_SERIF, Font.BOLD, 12));
    g.setColor(Color.BLACK);
    g.drawString(r.id, (int) (d[0] + radius * px + 3), (int) (d[1] - radius * px - 2));
  }

  private static void drawBody(Graphics2D g, AffineTransform t, double x, double y, double theta, double radius,
      double px, Color c, boolean filled) {
    double[] d = new double[2];
    t.transform(new double[] {x, y}, 0, d, 0, 1);
    double rp = Math.max(4, radius * px);
    Ellipse2D body = new Ellipse2D.Double(d[0] - rp, d[1] - rp, 2 * rp, 2 * rp);
    if (filled) {
      g.setColor(c);
      g.fill(body);
      g.setColor(Color.BLACK);
    } else {
      g.setColor(c);
    }
    g.setStroke(new BasicStroke(2f));
    g.draw(body);
    g.draw(new Line2D.Double(d[0], d[1], d[0] + rp * Math.cos(theta), d[1] - rp * Math.sin(theta)));
  }

  static String locName(byte s) {
    switch (s) {
      case robot_status_t.LOC_INITIALIZING: return "initializing";
      case robot_status_t.LOC_LOST: return "lost";
      case robot_status_t.LOC_CONVERGING: return "converging";
      case robot_status_t.LOC_LOCALIZED: return "localized";
      default: return "?" + s;
    }
  }

  static String navName(byte s) {
    String[] n = {"?", "idle", "planning", "following", "avoiding", "waiting", "stuck", "paused", "stopped", "arrived"};
    return s >= 0 && s < n.length ? n[s] : "?" + s;
  }

  static String taskName(byte s) {
    String[] n = {"?", "queued", "assigned", "active", "paused", "succeeded", "failed", "canceled", "rejected"};
    return s >= 0 && s < n.length ? n[s] : "?" + s;
  }

  private void drawSidebar(Graphics2D g, FleetModel m, int w, int h) {
    int x = w - SIDEBAR;
    g.setColor(new Color(28, 30, 36));
    g.fillRect(x, 0, SIDEBAR, h);
    g.setColor(Color.WHITE);
    g.setFont(new Font(Font.SANS_SERIF, Font.BOLD, 14));
    g.drawString("sonarfleet", x + 10, 20);
    g.setFont(new Font(Font.MONOSPACED, Font.PLAIN, 11));
    int y = 40;
    GridMap map = m.map();
    g.setColor(new Color(180, 180, 190));
    g.drawString(map == null ? "no map" : "map " + map.width + "x" + map.height + " @" + map.resolutionM, x + 10, y);
    y += 18;
    int i = 0;
    for (Map.Entry<String, FleetModel.Robot> e : m.robots().entrySet()) {
      FleetModel.Robot r = e.getValue();
      g.setColor(robotColor(i++));
      g.fillRect(x + 10, y - 9, 10, 10);
      g.setColor(Color.WHITE);
      String line = r.id;
      if (r.status != null) line += " " + locName(r.status.localization_state) + "/" + navName(r.status.navigation_state);
      else if (r.truth != null) line += " (truth only)";
      g.drawString(line, x + 26, y);
      y += 14;
      if (r.status != null && r.status.error_code != robot_status_t.ERROR_NONE) {
        g.setColor(new Color(255, 120, 120));
        g.drawString("  error " + r.status.error_code + " " + r.status.error_detail, x + 26, y);
        y += 14;
      }
      if (r.status != null && r.truth != null) {
        double err = Math.hypot(r.status.pose.x_m - r.truth.pose.x_m, r.status.pose.y_m - r.truth.pose.y_m);
        g.setColor(new Color(180, 180, 190));
        g.drawString(String.format("  error to truth %.2f m", err), x + 26, y);
        y += 14;
      }
    }
    y += 8;
    g.setColor(Color.WHITE);
    g.drawString("tasks: " + m.tasks().size(), x + 10, y);
    y += 14;
    for (task_status_t ts : m.tasks().values()) {
      if (y > h - 30) break;
      g.setColor(new Color(200, 200, 210));
      g.drawString(ts.task_id + " " + taskName(ts.state) + (ts.robot_id.isEmpty() ? "" : " " + ts.robot_id), x + 10, y);
      y += 14;
    }
    g.setColor(new Color(150, 150, 160));
    g.drawString("msgs " + m.messages() + " rejected " + m.rejected(), x + 10, h - 10);
  }
}
