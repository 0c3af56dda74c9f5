package sonarfleet.dashboard;

import java.io.IOException;
import java.nio.file.Files;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.List;
import java.util.regex.Matcher;
import java.util.regex.Pattern;

/**
 * Sonar mounting poses from a robot model YAML (config/robots/*.yaml), for robots that do not
 * publish ROBOT_INFO: only the `radius_m:` line and the `- {index: .., x_m: .., y_m: .., theta_deg: ..}`
 * mount lines are read.
 */
public final class SonarMounts {
  public final double[][] poses;  // [i] = {x_m, y_m, theta_rad} in base, by mount index
  public final double radiusM;

  public SonarMounts(double[][] poses, double radiusM) {
    this.poses = poses;
    this.radiusM = radiusM;
  }

  private static final Pattern MOUNT = Pattern.compile(
      "-\\s*\\{\\s*index:\\s*(\\d+)\\s*,\\s*x_m:\\s*([-+.0-9eE]+)\\s*,\\s*y_m:\\s*([-+.0-9eE]+)\\s*,\\s*theta_deg:\\s*([-+.0-9eE]+)");

  /** The mounts, or an IOException naming the file when it has none. */
  public static SonarMounts load(String path) throws IOException {
    List<double[]> found = new ArrayList<>();
    double radius = 0.17;
    for (String line : Files.readAllLines(Paths.get(path))) {
      Matcher m = MOUNT.matcher(line);
      if (m.find()) {
        int index = Integer.parseInt(m.group(1));
        while (found.size() <= index) found.add(null);
        found.set(index, new double[] {Double.parseDouble(m.group(2)), Double.parseDouble(m.group(3)),
            Math.toRadians(Double.parseDouble(m.group(4)))});
      } else if (line.trim().startsWith("radius_m:")) {
        radius = Double.parseDouble(line.replaceAll("#.*", "").split(":")[1].trim());
      }
    }
    if (found.isEmpty() || found.contains(null)) throw new IOException(path + ": no complete list of sonar mounts");
    return new SonarMounts(found.toArray(new double[0][]), radius);
  }
}
