package sonarfleet.dashboard;

import java.awt.event.ActionEvent;
import java.io.IOException;
import javax.swing.AbstractAction;
import javax.swing.Action;
import javax.swing.JDesktopPane;
import javax.swing.JInternalFrame;
import javax.swing.Timer;
import lcm.lcm.LCM;
import lcm.lcm.LCMDataInputStream;
import lcm.lcm.LCMSubscriber;
import lcm.spy.ChannelData;
import lcm.spy.SpyPlugin;

/**
 * lcm-spy plugin: right-click a sonarfleet robot channel (STATUS_*, GROUND_TRUTH_*, PARTICLES_*,
 * PATH_*, SONAR_*, ROBOT_INFO_*) and choose "Sonarfleet fleet view" for a live picture of the whole
 * fleet. It subscribes to every channel itself (LCM_DEFAULT_URL, as lcm-spy does without -l).
 * Java system properties: sonarfleet.map = a ROS map YAML to draw under the robots until a
 * MAP_MANIFEST arrives; sonarfleet.robot_model = a robot model YAML whose sonar mounts are used
 * for robots that publish no ROBOT_INFO.
 */
public class FleetViewPlugin implements SpyPlugin {
  private static final long[] HANDLED = {sonarfleet.robot_status_t.LCM_FINGERPRINT,
      sonarfleet.ground_truth_t.LCM_FINGERPRINT, sonarfleet.particle_cloud_t.LCM_FINGERPRINT,
      sonarfleet.path_t.LCM_FINGERPRINT, sonarfleet.sonar_scan_t.LCM_FINGERPRINT,
      sonarfleet.robot_info_t.LCM_FINGERPRINT, sonarfleet.task_status_t.LCM_FINGERPRINT};

  @Override
  public boolean canHandle(long fingerprint) {
    for (long f : HANDLED) {
      if (f == fingerprint) return true;
    }
    return false;
  }

  @Override
  public Action getAction(JDesktopPane desktop, ChannelData cd) {
    return new AbstractAction("Sonarfleet fleet view") {
      @Override
      public void actionPerformed(ActionEvent e) {
        open(desktop);
      }
    };
  }

  /** Builds the model from the system properties; problems go to stderr, never stop the view. */
  public static FleetModel modelFromProperties() {
    GridMap map = null;
    SonarMounts mounts = null;
    String mapPath = System.getProperty("sonarfleet.map", "");
    String modelPath = System.getProperty("sonarfleet.robot_model", "");
    if (!mapPath.isEmpty()) {
      try {
        map = MapLoader.load(mapPath);
      } catch (IOException | RuntimeException e) {
        System.err.println("fleet view: map: " + e.getMessage());
      }
    }
    if (!modelPath.isEmpty()) {
      try {
        mounts = SonarMounts.load(modelPath);
      } catch (IOException | RuntimeException e) {
        System.err.println("fleet view: robot model: " + e.getMessage());
      }
    }
    return new FleetModel(map, mounts);
  }

  /** Subscribes model to every channel of lcm. */
  public static void subscribe(LCM lcm, FleetModel model) {
    lcm.subscribe(".*", new LCMSubscriber() {
      @Override
      public void messageReceived(LCM l, String channel, LCMDataInputStream ins) {
        try {
          byte[] data = new byte[ins.available()];
          ins.readFully(data);
          model.handle(channel, data);
        } catch (IOException | RuntimeException e) {
          // counted by the model when it is a decode problem; a short read is the same to us
          model.handle(channel, new byte[0]);
        }
      }
    });
  }

  /** Opens the fleet view as an internal frame of lcm-spy's desktop. */
  public static JInternalFrame open(JDesktopPane desktop) {
    FleetModel model = modelFromProperties();
    try {
      subscribe(LCM.getSingleton(), model);
    } catch (RuntimeException e) {
      System.err.println("fleet view: cannot subscribe: " + e.getMessage());
    }
    FleetView view = new FleetView(model);
    JInternalFrame frame = new JInternalFrame("Sonarfleet fleet view", true, true, true, true);
    frame.setContentPane(view);
    frame.setSize(900, 620);
    desktop.add(frame);
    frame.setVisible(true);
    try {
      frame.setMaximum(true);  // lcm-spy gives each plugin a frame of its own: fill it
      frame.setSelected(true);
    } catch (java.beans.PropertyVetoException ignored) {
      // only focus; the frame is open either way
    }
    new Timer(100, ev -> view.repaint()).start();  // 10 Hz, the rate of STATUS_*
    return frame;
  }
}
