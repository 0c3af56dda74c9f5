package sonarfleet.dashboard;

import java.io.ByteArrayOutputStream;
import java.io.IOException;
import java.security.MessageDigest;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import java.util.Map;
import java.util.TreeMap;
import java.util.zip.Inflater;
import sonarfleet.ground_truth_t;
import sonarfleet.map_chunk_t;
import sonarfleet.map_manifest_t;
import sonarfleet.particle_cloud_t;
import sonarfleet.path_t;
import sonarfleet.robot_info_t;
import sonarfleet.robot_status_t;
import sonarfleet.sim_event_t;
import sonarfleet.sonar_reading_t;
import sonarfleet.sonar_scan_t;
import sonarfleet.task_status_t;

/**
 * What the fleet view shows, built from sonarfleet messages (channel table in lcmtypes/README.md).
 * handle() is called from LCM's thread, snapshot() from Swing's: every access is synchronized.
 */
public final class FleetModel {
  /** One sonar's latest reading, with the robot's estimated or true pose when it came. */
  public static final class SonarHit {
    public int index;
    public double rangeM;
    public byte status;
  }

  public static final class Robot {
    public final String id;
    public robot_status_t status;
    public ground_truth_t truth;
    public particle_cloud_t particles;
    public path_t path;
    public robot_info_t info;
    public double sonarMaxRangeM = 4.0;
    public double sonarHalfAngleRad = Math.toRadians(15);
    public final Map<Integer, SonarHit> sonar = new TreeMap<>();
    public final List<double[]> truthTrail = new ArrayList<>();
    public final List<double[]> estimateTrail = new ArrayList<>();
    public final List<double[]> collisions = new ArrayList<>();

    Robot(String id) { this.id = id; }
  }

  public static final int MAX_TRAIL = 4000;

  private final Map<String, Robot> robots = new TreeMap<>();
  private final Map<String, task_status_t> tasks = new TreeMap<>();
  private GridMap map;
  private long mapVersion;
  private map_manifest_t pendingManifest;
  private byte[][] pendingChunks;
  private final SonarMounts fallbackMounts;
  private long messages;
  private long rejected;
  private String lastProblem = "";

  /** fallbackMounts: sonar poses for robots that publish no ROBOT_INFO (may be empty). */
  public FleetModel(GridMap initialMap, SonarMounts fallbackMounts) {
    this.map = initialMap;
    this.fallbackMounts = fallbackMounts;
  }

  /** The robot id of "KIND_id" (ids have no '_'), or null. */
  static String robotId(String channel, String kind) {
    if (!channel.startsWith(kind + "_")) return null;
    String id = channel.substring(kind.length() + 1);
    return id.matches("[A-Za-z0-9-]{1,32}") ? id : null;
  }

  private Robot robot(String id) { return robots.computeIfAbsent(id, Robot::new); }

  /** Decodes one message; a message that does not decode is counted, never thrown. */
  public synchronized void handle(String channel, byte[] data) {
    try {
      ++messages;
      String id;
      if ((id = robotId(channel, "STATUS")) != null) {
        robot_status_t m = new robot_status_t(data);
        Robot r = robot(id);
        r.status = m;
        if (m.localization_state == robot_status_t.LOC_LOCALIZED) addTrail(r.estimateTrail, m.pose.x_m, m.pose.y_m);
      } else if ((id = robotId(channel, "GROUND_TRUTH")) != null) {
        ground_truth_t m = new ground_truth_t(data);
        Robot r = robot(id);
        r.truth = m;
        addTrail(r.truthTrail, m.pose.x_m, m.pose.y_m);
      } else if ((id = robotId(channel, "PARTICLES")) != null) {
        robot(id).particles = new particle_cloud_t(data);
      } else if ((id = robotId(channel, "PATH")) != null) {
        robot(id).path = new path_t(data);
      } else if ((id = robotId(channel, "ROBOT_INFO")) != null) {
        robot_info_t m = new robot_info_t(data);
        Robot r = robot(id);
        r.info = m;
        r.sonarMaxRangeM = m.sonar_max_range_m;
        r.sonarHalfAngleRad = m.sonar_half_angle_rad;
      } else if ((id = robotId(channel, "SONAR")) != null) {
        sonar_scan_t m = new sonar_scan_t(data);
        Robot r = robot(id);
        r.sonarMaxRangeM = m.max_range_m;
        r.sonarHalfAngleRad = m.half_angle_rad;
        for (sonar_reading_t s : m.readings) {
          SonarHit h = new SonarHit();
          h.index = s.index;
          h.rangeM = s.range_m;
          h.status = s.status;
          r.sonar.put(s.index, h);
        }
      } else if (channel.equals("TASK_STATUS")) {
        task_status_t m = new task_status_t(data);
        tasks.put(m.task_id, m);
      } else if (channel.equals("SIM_EVENT")) {
        sim_event_t m = new sim_event_t(data);
        if (m.type == sim_event_t.EVENT_COLLISION_WALL || m.type == sim_event_t.EVENT_COLLISION_ROBOT) {
          robot(m.robot_id).collisions.add(new double[] {m.pose.x_m, m.pose.y_m});
        }
      } else if (channel.equals("MAP_MANIFEST")) {
        onManifest(new map_manifest_t(data));
      } else if (channel.equals("MAP_CHUNK")) {
        onChunk(new map_chunk_t(data));
      }
    } catch (IOException | RuntimeException e) {
      ++rejected;
      lastProblem = channel + ": " + e.getMessage();
    }
  }

  private static void addTrail(List<double[]> trail, double x, double y) {
    if (!Double.isFinite(x) || !Double.isFinite(y)) return;
    if (!trail.isEmpty()) {
      double[] last = trail.get(trail.size() - 1);
      if (Math.hypot(last[0] - x, last[1] - y) < 0.02) return;
    }
    trail.add(new double[] {x, y});
    if (trail.size() > MAX_TRAIL) trail.subList(0, trail.size() - MAX_TRAIL).clear();
  }

  private void onManifest(map_manifest_t m) {
    if (m.map_version == mapVersion || m.encoding != map_manifest_t.ENC_ZLIB_INT8) return;
    if (pendingManifest == null || pendingManifest.map_version != m.map_version) {
      pendingManifest = m;
      pendingChunks = new byte[m.num_chunks][];
    }
  }

  private void onChunk(map_chunk_t c) throws IOException {
    map_manifest_t m = pendingManifest;
    if (m == null || c.map_version != m.map_version || c.chunk_index < 0 || c.chunk_index >= m.num_chunks) return;
    byte[] sha = sha256(Arrays.copyOf(c.data, c.num_bytes));
    if (!Arrays.equals(sha, m.chunk_sha256[c.chunk_index])) throw new IOException("chunk sha256 mismatch");
    pendingChunks[c.chunk_index] = Arrays.copyOf(c.data, c.num_bytes);
    ByteArrayOutputStream all = new ByteArrayOutputStream();
    for (byte[] b : pendingChunks) {
      if (b == null) return;
      all.write(b);
    }
    byte[] payload = all.toByteArray();
    if (!Arrays.equals(sha256(payload), m.sha256)) throw new IOException("map sha256 mismatch");
    Inflater inf = new Inflater();
    inf.setInput(payload);
    byte[] cells = new byte[m.width * m.height];
    try {
      int n = inf.inflate(cells);
      if (n != cells.length) throw new IOException("map inflates to " + n + " bytes, not " + cells.length);
    } catch (java.util.zip.DataFormatException e) {
      throw new IOException("map payload is not zlib: " + e.getMessage());
    } finally {
      inf.end();
    }
    map = new GridMap(m.width, m.height, m.resolution_m, m.origin.x_m, m.origin.y_m, cells,
        "MAP_MANIFEST version " + m.map_version);
    mapVersion = m.map_version;
    pendingManifest = null;
  }

  private static byte[] sha256(byte[] b) {
    try {
      return MessageDigest.getInstance("SHA-256").digest(b);
    } catch (java.security.NoSuchAlgorithmException e) {
      throw new IllegalStateException(e);
    }
  }

  /** Sonar mounts (x, y, theta in base) of robot r: its ROBOT_INFO, else the fallback model. */
  public double[][] mounts(Robot r) {
    if (r.info != null) {
      double[][] out = new double[r.info.num_sonars][];
      for (int i = 0; i < r.info.num_sonars; ++i) {
        out[i] = new double[] {r.info.sonar_poses[i].x_m, r.info.sonar_poses[i].y_m, r.info.sonar_poses[i].theta_rad};
      }
      return out;
    }
    return fallbackMounts == null ? new double[0][] : fallbackMounts.poses;
  }

  public double radius(Robot r) { return r.info != null ? r.info.radius_m : fallbackMounts != null ? fallbackMounts.radiusM : 0.17; }

  /** A consistent view for drawing: runs f with the model locked. */
  public synchronized void read(java.util.function.Consumer<FleetModel> f) { f.accept(this); }

  public Map<String, Robot> robots() { return robots; }
  public Map<String, task_status_t> tasks() { return tasks; }
  public GridMap map() { return map; }
  public long messages() { return messages; }
  public long rejected() { return rejected; }
  public String lastProblem() { return lastProblem; }
}
